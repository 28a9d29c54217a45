# Table-service integration tests: the real spingrasp-coordinator and spingrasp-worker
# executables as child processes, real Cyclone DDS on loopback (a domain id per test process), a real
# SQLite file in a temporary folder. Label "integration"; each bounded by its TIMEOUT.
if(TARGET spingrasp-coordinator AND TARGET spingrasp-worker)
  # name            timeout [s]
  set(table_tests
    end_to_end        240
    fallback          240
    worker_kill       240
    coordinator_kill  240
    sigstop           240
    poison            300
    hang              300
    packet_loss       240
    bad_input         180
    worker_protocol   120
    writer            180
    chaos             420)
  list(LENGTH table_tests n)
  math(EXPR last "${n} - 1")
  foreach(i RANGE 0 ${last} 2)
    list(GET table_tests ${i} name)
    math(EXPR j "${i} + 1")
    list(GET table_tests ${j} timeout)
    spingrasp_test(table_${name}_test
      SOURCES table_${name}_test.cc table_support.cc
      DEPS spingrasp::coordinator spingrasp::proto spingrasp::storage SQLite::SQLite3
      TIMEOUT ${timeout}
      PROCESSORS 2
      LABELS integration)
    target_compile_definitions(table_${name}_test PRIVATE
      SPINGRASP_COORDINATOR_PATH="$<TARGET_FILE:spingrasp-coordinator>"
      SPINGRASP_WORKER_PATH="$<TARGET_FILE:spingrasp-worker>"
      SPINGRASP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(table_${name}_test spingrasp-coordinator spingrasp-worker)
  endforeach()
endif()
