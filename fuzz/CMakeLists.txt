# libFuzzer targets on every decoder and parser of outside input (fuzz/README.md lists them).
# A project of its own, so that the normal GCC build never sees it:
#   cmake -S fuzz -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
#   cmake --build build-fuzz --target fuzzers -j2
# (fuzz/run.sh does both and runs the targets). It adds the whole tree below it with tests and
# benchmarks off, so the libraries keep their own CMakeLists.txt; only the libraries that the fuzz
# targets link are compiled, all of them with -fsanitize=fuzzer-no-link,address,undefined.
cmake_minimum_required(VERSION 3.22)
project(SpinGraspFuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "fuzz/: libFuzzer needs clang: -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Fuzz CACHE STRING "Build type" FORCE)
endif()
# Asserts stay on (no NDEBUG): a broken internal invariant reached from input is a finding too.
set(CMAKE_C_FLAGS_FUZZ "-O1 -g" CACHE STRING "")
set(CMAKE_CXX_FLAGS_FUZZ "-O1 -g" CACHE STRING "")

set(SPINGRASP_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(SPINGRASP_BUILD_BENCH OFF CACHE BOOL "" FORCE)

# Every library of the tree: coverage edges for libFuzzer, ASan and UBSan; UBSan aborts on its first
# report so that libFuzzer records the input.
set(SPINGRASP_SANITIZERS address,undefined)
add_compile_options(-fsanitize=fuzzer-no-link,${SPINGRASP_SANITIZERS} -fno-sanitize-recover=all
                    -fno-omit-frame-pointer -Wno-unknown-warning-option)
get_filename_component(SPINGRASP_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
add_subdirectory(${SPINGRASP_ROOT} tree)

# The tree's -march (SPINGRASP_ARCH, top-level CMakeLists.txt) applies below it only; the targets
# here need the same one. Eigen's allocation depends on it: with AVX (x86-64-v3) a dynamic matrix is
# allocated 32-byte aligned by Eigen's own aligned malloc and must be freed by the matching code, so
# a target compiled without it freeing a Scenario the tree allocated is an invalid free (every
# target that loads the scenario crashed on its first inputs that way).
include(${SPINGRASP_ROOT}/cmake/SpinGraspArch.cmake)
spingrasp_select_arch("${SPINGRASP_ARCH}" spingrasp_fuzz_march)

# spingrasp_fuzzer(<name> DEPS ...): fuzz/<name>.cc -> bin/<name>, linked with libFuzzer's main.
set(SPINGRASP_FUZZERS "")
function(spingrasp_fuzzer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${name}.cc fuzz_util.cc)
  target_include_directories(${name} PRIVATE ${SPINGRASP_ROOT})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  if(spingrasp_fuzz_march)
    target_compile_options(${name} PRIVATE -march=${spingrasp_fuzz_march})
  endif()
  target_compile_definitions(${name} PRIVATE SPINGRASP_SOURCE_DIR="${SPINGRASP_ROOT}")
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${SPINGRASP_SANITIZERS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  set(SPINGRASP_FUZZERS ${SPINGRASP_FUZZERS} ${name} PARENT_SCOPE)
endfunction()

spingrasp_fuzzer(scenario_yaml_fuzz DEPS spingrasp::model)
spingrasp_fuzzer(urdf_fuzz DEPS spingrasp::model)
spingrasp_fuzzer(scenario_bundle_fuzz DEPS spingrasp::model)
spingrasp_fuzzer(search_json_fuzz DEPS spingrasp::search)
spingrasp_fuzzer(assignment_codec_fuzz DEPS spingrasp::protocol)
spingrasp_fuzzer(result_codec_fuzz DEPS spingrasp::protocol spingrasp::coordinator)
spingrasp_fuzzer(dds_validate_fuzz DEPS spingrasp::proto)
spingrasp_fuzzer(plan_codec_fuzz DEPS spingrasp::protocol spingrasp::plan_service)
spingrasp_fuzzer(trajectory_csv_fuzz DEPS spingrasp::pictures)
spingrasp_fuzzer(trial_csv_fuzz DEPS spingrasp::pictures)
spingrasp_fuzzer(grid_fuzz DEPS spingrasp::coordinator)

add_custom_target(fuzzers DEPENDS ${SPINGRASP_FUZZERS})
