# Small helpers shared by every module's CMakeLists.txt.

# spingrasp_library(<name> SOURCES ... [DEPS ...])
# Makes static library spingrasp_<name> with alias spingrasp::<name>; the repository root is the
# include root, so headers are included as "planner/dynamics/rigid_body.h".
function(spingrasp_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(spingrasp_${name} STATIC ${ARG_SOURCES})
  add_library(spingrasp::${name} ALIAS spingrasp_${name})
  target_compile_features(spingrasp_${name} PUBLIC cxx_std_17)
  target_include_directories(spingrasp_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
  # -Wmaybe-uninitialized fires inside Boost.Odeint's state wrappers (false positives).
  target_compile_options(spingrasp_${name} PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
  set_target_properties(spingrasp_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(spingrasp_${name} PUBLIC ${ARG_DEPS})
endfunction()

# spingrasp_test(<name> SOURCES ... [DEPS ...] [TIMEOUT s] [LABELS ...] [RESOURCE_LOCK ...] [PROCESSORS n])
# One GoogleTest executable, registered with ctest as one test (the suite's cases run inside it).
# Its main (tests/support/gtest_main.cc) exits 77 when a case skipped itself and none failed: ctest
# then shows the test as skipped, not passed. RESOURCE_LOCK: ctest -j never runs two tests holding
# the same lock at once. PROCESSORS: the cores the test occupies (ctest -jN runs tests whose sum fits
# N): a test that starts several solving processes (a coordinator and workers, a daemon and its
# clients) says 2, so that on the suite's 2 cores it runs alone and no other test slows its processes.
function(spingrasp_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT;PROCESSORS" "SOURCES;DEPS;LABELS;RESOURCE_LOCK" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} spingrasp_gtest_main)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} SKIP_RETURN_CODE 77
    ENVIRONMENT "SPINGRASP_SOURCE_DIR=${PROJECT_SOURCE_DIR};SPINGRASP_BINARY_DIR=${PROJECT_BINARY_DIR}")
  if(ARG_RESOURCE_LOCK)
    set_tests_properties(${name} PROPERTIES RESOURCE_LOCK "${ARG_RESOURCE_LOCK}")
  endif()
  if(ARG_PROCESSORS)
    set_tests_properties(${name} PROPERTIES PROCESSORS ${ARG_PROCESSORS})
  endif()
  if(ARG_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()
