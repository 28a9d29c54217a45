# The table-building coordinator: grid files, the task state machine over storage, the DDS service
# and the spingrasp-coordinator executable; spingrasp-status. What the coordinator and the workers
# must agree on is spingrasp::protocol (protocol/).

spingrasp_library(coordinator
  SOURCES grid.cc dispatcher.cc task_rows.cc service.cc writer_lock.cc
  DEPS spingrasp::protocol spingrasp::storage spingrasp::model spingrasp::search spingrasp::runtime spingrasp::strict_yaml yaml-cpp)

add_executable(spingrasp-coordinator main.cc)
target_link_libraries(spingrasp-coordinator PRIVATE spingrasp::coordinator CLI11::CLI11)
target_compile_options(spingrasp-coordinator PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
set_target_properties(spingrasp-coordinator PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# spingrasp-status: tables, progress, running and failed tasks (SQLite, read-only), live workers (DDS).
add_executable(spingrasp-status status_main.cc)
target_link_libraries(spingrasp-status PRIVATE spingrasp::storage spingrasp::proto spingrasp::runtime CLI11::CLI11
                      nlohmann_json::nlohmann_json)
target_compile_options(spingrasp-status PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
set_target_properties(spingrasp-status PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# spingrasp-table: a table's look-up entries to a file and back, and a file's scenario check.
add_executable(spingrasp-table table_main.cc)
target_link_libraries(spingrasp-table PRIVATE spingrasp::coordinator CLI11::CLI11)
target_compile_options(spingrasp-table PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
set_target_properties(spingrasp-table PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
