# The fuzz corpora replayed in the suite (replay_test.cc): every fuzz/<target>.cc compiled with the
# normal compiler, its LLVMFuzzerTestOneInput renamed FuzzOne_<target>, all linked into one test.
set(root ${PROJECT_SOURCE_DIR})
set(targets scenario_yaml_fuzz urdf_fuzz scenario_bundle_fuzz search_json_fuzz assignment_codec_fuzz result_codec_fuzz
            plan_codec_fuzz trajectory_csv_fuzz trial_csv_fuzz grid_fuzz dds_validate_fuzz)
# FuzzedDataProvider (dds_validate, result_codec, plan_codec) is a header-only part of clang's libFuzzer;
# without it those three targets are left out of the replay (the rest need nothing of clang).
find_path(SPINGRASP_FUZZED_DATA_PROVIDER_DIR fuzzer/FuzzedDataProvider.h
          PATHS /usr/lib/llvm-16/lib/clang/16/include /usr/lib/llvm-15/lib/clang/15.0.7/include
                /usr/lib/llvm-14/lib/clang/14.0.6/include /usr/lib/clang/14/include)
if(NOT SPINGRASP_FUZZED_DATA_PROVIDER_DIR)
  file(GLOB provider_dirs /usr/lib/llvm-*/lib/clang/*/include)
  foreach(d ${provider_dirs})
    if(EXISTS ${d}/fuzzer/FuzzedDataProvider.h)
      set(SPINGRASP_FUZZED_DATA_PROVIDER_DIR ${d} CACHE PATH "" FORCE)
    endif()
  endforeach()
endif()
if(NOT SPINGRASP_FUZZED_DATA_PROVIDER_DIR)
  message(STATUS "fuzz replay: fuzzer/FuzzedDataProvider.h not found (clang); dds_validate, result_codec and plan_codec not replayed")
  list(REMOVE_ITEM targets dds_validate_fuzz result_codec_fuzz plan_codec_fuzz)
endif()
set(sources replay_test.cc ${root}/fuzz/fuzz_util.cc)
set(names "")
foreach(t ${targets})
  list(APPEND sources ${root}/fuzz/${t}.cc)
  set_source_files_properties(${root}/fuzz/${t}.cc PROPERTIES COMPILE_DEFINITIONS "LLVMFuzzerTestOneInput=FuzzOne_${t}")
  string(APPEND names "SPINGRASP_FUZZ_TARGET(${t}) ")
endforeach()
spingrasp_test(fuzz_corpus_replay_test SOURCES ${sources}
  DEPS spingrasp::model spingrasp::search spingrasp::protocol spingrasp::proto spingrasp::plan_service
       spingrasp::pictures spingrasp::coordinator
  TIMEOUT 120)
target_include_directories(fuzz_corpus_replay_test PRIVATE ${root})
if(SPINGRASP_FUZZED_DATA_PROVIDER_DIR)
  # -idirafter: the header only, never clang's other built-in headers ahead of GCC's.
  target_compile_options(fuzz_corpus_replay_test PRIVATE -idirafter ${SPINGRASP_FUZZED_DATA_PROVIDER_DIR})
endif()
target_compile_definitions(fuzz_corpus_replay_test PRIVATE SPINGRASP_SOURCE_DIR="${root}"
                           "SPINGRASP_FUZZ_TARGETS=${names}")
