# End-to-end tests of the planning daemon and its clients: real processes, real Cyclone DDS on
# loopback (a domain id per test process), a real SQLite table built from real RunStart outcomes.
spingrasp_test(services_daemon_test
  SOURCES daemon_test.cc test_support.cc
  DEPS spingrasp::plan_service spingrasp::search SQLite::SQLite3
  TIMEOUT 600 PROCESSORS 2 LABELS integration dds)
add_dependencies(services_daemon_test spingrasp-daemon spingrasp-plan spingrasp-evaluate)
# The daemon's fair queue, in-process (fast).
spingrasp_test(services_fair_queue_test SOURCES fair_queue_test.cc TIMEOUT 30)
target_include_directories(services_fair_queue_test PRIVATE ${PROJECT_SOURCE_DIR})
# The daemon/client codec without DDS (fast).
spingrasp_test(services_plan_codec_test
  SOURCES plan_codec_test.cc test_support.cc
  DEPS spingrasp::plan_service spingrasp::search
  TIMEOUT 120)
# The pictures (svg_plot, pictures) and spingrasp-plot: no DDS, no planner (fast).
spingrasp_test(services_pictures_test
  SOURCES pictures_test.cc xml_check.cc
  DEPS spingrasp::pictures
  TIMEOUT 120)
add_dependencies(services_pictures_test spingrasp-plot)
# The common numeric-option checker, and every executable's use of it (their --help and the hostile
# values on the real executables; no DDS, no planning: fast).
spingrasp_test(services_option_check_test SOURCES option_check_test.cc DEPS spingrasp::runtime TIMEOUT 120)
add_dependencies(services_option_check_test spingrasp spingrasp-daemon spingrasp-plan spingrasp-evaluate spingrasp-plot
                 spingrasp-coordinator spingrasp-worker spingrasp-status)
# Output files of every writing command: checked before the work, no temporary left on failure (fast).
spingrasp_test(services_output_path_test SOURCES output_path_test.cc DEPS spingrasp::runtime TIMEOUT 120)
add_dependencies(services_output_path_test spingrasp spingrasp-plan spingrasp-evaluate spingrasp-plot)
# Database use by the real executables: the daemon on a read-only folder with a bad row, one exit code
# for an unusable database file in every tool (real SQLite files; the daemon on DDS loopback).
spingrasp_test(services_database_use_test
  SOURCES database_use_test.cc test_support.cc
  DEPS spingrasp::plan_service spingrasp::search SQLite::SQLite3 CLI11::CLI11
  TIMEOUT 300 LABELS dds)
target_include_directories(services_database_use_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(services_database_use_test spingrasp-daemon spingrasp-status spingrasp-evaluate spingrasp-coordinator
                 spingrasp-plan)
# Log injection: escaped text lines, and the real daemon refusing an id with a newline (DDS loopback).
spingrasp_test(services_log_escape_test
  SOURCES log_escape_test.cc test_support.cc
  DEPS spingrasp::plan_service spingrasp::search SQLite::SQLite3
  TIMEOUT 300 LABELS dds)
target_include_directories(services_log_escape_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(services_log_escape_test spingrasp-daemon spingrasp-status spingrasp-coordinator spingrasp-worker
                 spingrasp-plan)
# A table that learns: the daemon with --learn, restarted on its learned file; spingrasp-table failures
# and import of it (DDS loopback, real SQLite).
spingrasp_test(services_learning_test
  SOURCES learning_test.cc test_support.cc
  DEPS spingrasp::plan_service spingrasp::search spingrasp::coordinator SQLite::SQLite3
  TIMEOUT 600 PROCESSORS 2 LABELS integration dds)
target_include_directories(services_learning_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(services_learning_test spingrasp-daemon spingrasp-table)
# The local jobs end to end: `spingrasp solve`, `search` (two processes) and `simulate` of the known
# feasible start, their trajectory files read against docs/trajectory-format.md (output_readers.h).
spingrasp_test(services_cli_end_to_end_test
  SOURCES cli_end_to_end_test.cc
  DEPS nlohmann_json::nlohmann_json
  TIMEOUT 300 PROCESSORS 2 LABELS integration)
target_include_directories(services_cli_end_to_end_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(services_cli_end_to_end_test spingrasp)
# The online paths end to end on a table of the known feasible start: spingrasp-plan --csv --view --svg
# --recheck against a real daemon (DDS loopback), spingrasp-evaluate --plots --csv in-process; the
# outputs read by output_readers.h, the XML parser of xml_check.cc and headless chromium.
spingrasp_test(services_plan_end_to_end_test
  SOURCES plan_end_to_end_test.cc test_support.cc xml_check.cc
  DEPS spingrasp::plan_service spingrasp::search SQLite::SQLite3 nlohmann_json::nlohmann_json
  TIMEOUT 600 PROCESSORS 2 LABELS integration dds)
target_include_directories(services_plan_end_to_end_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(services_plan_end_to_end_test spingrasp-daemon spingrasp-plan spingrasp-evaluate)
# The 3D replay pages: `spingrasp view` of a solved manoeuvre loaded in Debian's headless chromium
# (software WebGL), the page's state held against the trajectory file; bad input refused (no DDS).
spingrasp_test(services_replay_test
  SOURCES replay_test.cc
  DEPS nlohmann_json::nlohmann_json
  TIMEOUT 300 LABELS integration)
target_include_directories(services_replay_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(services_replay_test spingrasp)
# The example C client (services/examples/c_client) against the real daemon on the shipped entries
# imported into SQLite with spingrasp-table: a success at an entry's key at the grasp time, its
# epoch state against the planner's, a bad request naming the field (DDS loopback).
spingrasp_test(services_c_client_test
  SOURCES c_client_test.cc test_support.cc
  DEPS spingrasp::plan_service spingrasp::search
  TIMEOUT 600 PROCESSORS 2 LABELS integration dds)
target_include_directories(services_c_client_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(services_c_client_test spingrasp-daemon spingrasp-table spingrasp-c-client)
# The client protocol against the real daemon on the shipped entries (spingrasp-table import): the
# key kind against the epoch state of one Target, the epoch and key echoed by every reply, the phase
# spans and spingrasp-plan --reply-csv, two clients at once each receiving only its own replies.
spingrasp_test(services_client_protocol_test
  SOURCES client_protocol_test.cc test_support.cc
  DEPS spingrasp::plan_service spingrasp::search
  TIMEOUT 600 PROCESSORS 2 LABELS integration dds)
target_include_directories(services_client_protocol_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(services_client_protocol_test spingrasp-daemon spingrasp-table spingrasp-plan)
# Plan protocol versions 1 and 2 refusing each other by name: spingrasp-plan and spingrasp-c-client
# facing a version-1 request reader, a version-1 client facing the real daemon (DDS loopback).
spingrasp_test(services_protocol_version_test
  SOURCES protocol_version_test.cc test_support.cc
  DEPS spingrasp::plan_service spingrasp::search
  TIMEOUT 600 LABELS integration dds)
target_include_directories(services_protocol_version_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(services_protocol_version_test spingrasp-daemon spingrasp-table spingrasp-plan spingrasp-c-client)
# Two daemons of one --group on the shipped entries: each request planned by one of them, a killed
# one's queued requests planned by the other from the clients' re-sends (DDS loopback, real SQLite).
spingrasp_test(services_daemon_group_test
  SOURCES daemon_group_test.cc test_support.cc
  DEPS spingrasp::plan_service spingrasp::search
  TIMEOUT 900 PROCESSORS 2 LABELS integration dds)
target_include_directories(services_daemon_group_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(services_daemon_group_test spingrasp-daemon spingrasp-table spingrasp-plan)
