# `spingrasp`: the command-line entry point for local jobs (simulate, solve, search, view).
add_executable(spingrasp main.cc parallel_search.cc)
target_link_libraries(spingrasp PRIVATE spingrasp::search spingrasp::model spingrasp::replay spingrasp::runtime CLI11::CLI11)
target_compile_features(spingrasp PRIVATE cxx_std_17)
target_compile_options(spingrasp PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
set_target_properties(spingrasp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
