# The table-building coordinator: grid files, the task state machine over storage, the DDS service
# and the spingrasp-coordinator executable; and spingrasp::task_codec, what coordinator and workers
# must agree on (build version, solver options JSON, status codes), linked by both.

# The version both sides compare: bump the +wireN suffix here whenever a change alters results or the
# meaning of a message field, so that mixed builds refuse each other's tasks. A plain variable, not a
# cache entry, so that an existing build directory picks a bump up (a cache entry kept the old one);
# -DSPINGRASP_BUILD_VERSION_OVERRIDE=... replaces it, e.g. to tag a deployment.
set(SPINGRASP_BUILD_VERSION_OVERRIDE "" CACHE STRING
    "Replaces the build version carried by coordinator/worker messages (empty: the source's)")
if(SPINGRASP_BUILD_VERSION_OVERRIDE)
  set(spingrasp_build_version "${SPINGRASP_BUILD_VERSION_OVERRIDE}")
else()
  set(spingrasp_build_version "${PROJECT_VERSION}+wire3")
endif()

spingrasp_library(task_codec
  SOURCES task_codec.cc
  DEPS spingrasp::proto spingrasp::search spingrasp::service_log nlohmann_json::nlohmann_json)
target_compile_definitions(spingrasp_task_codec PRIVATE SPINGRASP_BUILD_VERSION="${spingrasp_build_version}")

spingrasp_library(coordinator
  SOURCES grid.cc dispatcher.cc service.cc writer_lock.cc
  DEPS spingrasp::task_codec spingrasp::storage spingrasp::model spingrasp::search yaml-cpp)

add_executable(spingrasp-coordinator main.cc)
target_link_libraries(spingrasp-coordinator PRIVATE spingrasp::coordinator CLI11::CLI11)
target_compile_options(spingrasp-coordinator PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
set_target_properties(spingrasp-coordinator PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# spingrasp-status: tables, progress, running and failed tasks (SQLite, read-only), live workers (DDS).
add_executable(spingrasp-status status_main.cc)
target_link_libraries(spingrasp-status PRIVATE spingrasp::storage spingrasp::proto spingrasp::service_log CLI11::CLI11
                      nlohmann_json::nlohmann_json)
target_compile_options(spingrasp-status PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
set_target_properties(spingrasp-status PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
