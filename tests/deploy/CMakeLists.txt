# Deployment tests: DDS Security with certificates made by deploy/make-security.sh, a
# multi-host cluster in network namespaces (root; skipped with the reason otherwise), the sockets
# bound to the cluster interface there, and the
# operations tools (spingrasp-status, structured logs). Real processes, real DDS, real SQLite.
# Label "deploy"; each bounded by its TIMEOUT (the namespace test also by its own hard deadline,
# which removes its namespaces before the ctest timeout could kill it).
if(TARGET spingrasp-coordinator AND TARGET spingrasp-worker AND TARGET spingrasp-daemon AND TARGET spingrasp-plan
   AND TARGET spingrasp-status)
  # name       timeout [s]
  set(deploy_tests
    security   240
    netns      480
    bind       240
    status     180)
  list(LENGTH deploy_tests n)
  math(EXPR last "${n} - 1")
  foreach(i RANGE 0 ${last} 2)
    list(GET deploy_tests ${i} name)
    math(EXPR j "${i} + 1")
    list(GET deploy_tests ${j} timeout)
    spingrasp_test(deploy_${name}_test
      SOURCES deploy_${name}_test.cc deploy_support.cc netns_lab.cc udp_sockets.cc ../integration/table_support.cc
      DEPS spingrasp::coordinator spingrasp::proto spingrasp::storage SQLite::SQLite3 nlohmann_json::nlohmann_json
      TIMEOUT ${timeout}
      PROCESSORS 2
      LABELS deploy)
    target_compile_definitions(deploy_${name}_test PRIVATE
      SPINGRASP_COORDINATOR_PATH="$<TARGET_FILE:spingrasp-coordinator>"
      SPINGRASP_WORKER_PATH="$<TARGET_FILE:spingrasp-worker>"
      SPINGRASP_DAEMON_PATH="$<TARGET_FILE:spingrasp-daemon>"
      SPINGRASP_PLAN_PATH="$<TARGET_FILE:spingrasp-plan>"
      SPINGRASP_STATUS_PATH="$<TARGET_FILE:spingrasp-status>"
      SPINGRASP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(deploy_${name}_test spingrasp-coordinator spingrasp-worker spingrasp-daemon spingrasp-plan
                     spingrasp-status)
  endforeach()
  # The namespace test's daemon serves an entry from a real RunStart (the daemon test's table builder).
  target_sources(deploy_netns_test PRIVATE ../services/test_support.cc)
  target_link_libraries(deploy_netns_test PRIVATE spingrasp::plan_service spingrasp::search)
  # The bind test's daemon reads a small table (tests/services/small_table.h).
  target_link_libraries(deploy_bind_test PRIVATE spingrasp::plan_service)
endif()

spingrasp_test(deploy_units_test SOURCES deploy_units_test.cc TIMEOUT 30 LABELS deploy)

spingrasp_test(deploy_log_test SOURCES deploy_log_test.cc DEPS spingrasp::runtime nlohmann_json::nlohmann_json
  TIMEOUT 30 LABELS deploy)

# Loopback that is loopback: the sockets real processes hold on the loopback configuration, and the
# bind policy on the shipped and inline configurations.
spingrasp_test(deploy_loopback_test SOURCES deploy_loopback_test.cc udp_sockets.cc
  DEPS spingrasp::proto spingrasp::plan_service SQLite::SQLite3
  TIMEOUT 120 LABELS deploy dds)
target_include_directories(deploy_loopback_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(deploy_loopback_test spingrasp-coordinator spingrasp-worker spingrasp-daemon)

# The README's main job in small: deploy/run-local.sh (tiny grid, 3 starts, 2 workers) then
# deploy/evaluate-local.sh (2 trials over DDS), their outputs read by the tests' own readers.
spingrasp_test(deploy_main_job_test
  SOURCES deploy_main_job_test.cc ../services/test_support.cc ../services/xml_check.cc
  DEPS spingrasp::plan_service spingrasp::search SQLite::SQLite3 nlohmann_json::nlohmann_json
  TIMEOUT 900 PROCESSORS 2 LABELS deploy dds)
target_include_directories(deploy_main_job_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(deploy_main_job_test spingrasp-coordinator spingrasp-worker spingrasp-daemon spingrasp-evaluate
                 spingrasp-status)
