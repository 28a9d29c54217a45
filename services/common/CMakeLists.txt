# spingrasp::service_log: the structured log records (text or JSON lines) and the wall clock of every
# service executable (coordinator, worker, daemon, status); no DDS or SQLite.
spingrasp_library(service_log SOURCES log.cc)

# spingrasp::plan_service: what the planning daemon and its clients share (table loading, request
# checks, message conversions, the re-check of a returned plan, the DDS client).
spingrasp_library(plan_service
  SOURCES plan_codec.cc plan_client.cc
  DEPS spingrasp::lookup spingrasp::proto spingrasp::storage spingrasp::model spingrasp::service_log)
