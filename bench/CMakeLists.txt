# Benchmarks: executables that print their figures with machine and settings (never timed tests).
function(spingrasp_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE spingrasp::planner)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

spingrasp_bench(core_bench core_bench.cc)
spingrasp_bench(solve_bench solve_bench.cc)
spingrasp_bench(reach_scan reach_scan.cc)
spingrasp_bench(region_scan region_scan.cc)
spingrasp_bench(self_clearance self_clearance.cc)
spingrasp_bench(warm_start_bench warm_start_bench.cc)
spingrasp_bench(recheck_bench recheck_bench.cc)
spingrasp_bench(nlp_fingerprint nlp_fingerprint.cc)
spingrasp_bench(report_fingerprint report_fingerprint.cc)

# ---- table service: bench/table_throughput.sh runs a coordinator and workers and calls
# table_throughput_sizes for message sizes and the coordinator's database work per task.
if(TARGET spingrasp_coordinator)
  add_executable(table_throughput_sizes table_throughput_sizes.cc)
  target_link_libraries(table_throughput_sizes PRIVATE spingrasp::coordinator)
  target_compile_options(table_throughput_sizes PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
  set_target_properties(table_throughput_sizes PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
# ---- end of the table service block

# plan_fingerprint: online plans of seeded trials as exact text, to diff a refactoring's before and after.
if(TARGET spingrasp_plan_service AND TARGET spingrasp_evaluation)
  add_executable(plan_fingerprint plan_fingerprint.cc)
  target_link_libraries(plan_fingerprint PRIVATE spingrasp::evaluation spingrasp::plan_service)
  target_compile_options(plan_fingerprint PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
  set_target_properties(plan_fingerprint PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
