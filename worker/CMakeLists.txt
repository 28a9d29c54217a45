# The table-building worker: runs tasks (the global search of one grid point) handed out by
# spingrasp-coordinator over DDS. One task, and one Ipopt solve, at a time per process. The task
# runner and the attempt state machine know nothing of DDS; the service is their DDS shell.
spingrasp_library(worker
  SOURCES attempt.cc task_runner.cc service.cc
  DEPS spingrasp::protocol spingrasp::model spingrasp::search spingrasp::runtime)

add_executable(spingrasp-worker main.cc)
target_link_libraries(spingrasp-worker PRIVATE spingrasp::worker CLI11::CLI11)
target_compile_options(spingrasp-worker PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
set_target_properties(spingrasp-worker PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
