# spingrasp::protocol: both directions of every message the services exchange beyond the IDL's own
# checks (proto/validate.h): the table's TaskAssignment (assignment_codec) and TaskResult
# (result_codec), the planning daemon's PlanRequest / PlanReply (plan_codec), with what they carry:
# the build version, the table's solver options (solver_options) and the solve statuses
# (status_codes). The coordinator, the worker, the daemon and its clients all link this one library,
# so that neither side of a message can drift from the other. It owns its message types and knows
# nothing of storage: the coordinator converts between them and storage's rows (coordinator/task_rows.h).

# The version both sides compare: bump the +wireN suffix here whenever a change alters results or the
# meaning of a message field, so that mixed builds refuse each other's tasks. A plain variable, not a
# cache entry, so that an existing build directory picks a bump up (a cache entry kept the old one);
# -DSPINGRASP_BUILD_VERSION_OVERRIDE=... replaces it, e.g. to tag a deployment.
set(SPINGRASP_BUILD_VERSION_OVERRIDE "" CACHE STRING
    "Replaces the build version carried by coordinator/worker messages (empty: the source's)")
if(SPINGRASP_BUILD_VERSION_OVERRIDE)
  set(spingrasp_build_version "${SPINGRASP_BUILD_VERSION_OVERRIDE}")
else()
  set(spingrasp_build_version "${PROJECT_VERSION}+wire6")
endif()

spingrasp_library(protocol
  SOURCES build_version.cc status_codes.cc solver_options.cc assignment_codec.cc result_codec.cc plan_codec.cc
  DEPS spingrasp::proto spingrasp::search spingrasp::lookup spingrasp::runtime
       nlohmann_json::nlohmann_json)
set_source_files_properties(build_version.cc PROPERTIES
                            COMPILE_DEFINITIONS "SPINGRASP_BUILD_VERSION=\"${spingrasp_build_version}\"")
