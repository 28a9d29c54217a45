# Benchmarks: executables that print their figures with machine and settings (never timed tests).
function(spingrasp_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE spingrasp::planner)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

spingrasp_bench(core_bench core_bench.cc)
spingrasp_bench(solve_bench solve_bench.cc)
