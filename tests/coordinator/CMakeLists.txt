# Unit tests of spingrasp::coordinator (no DDS, in-memory SQLite). The processes over DDS are tested
# in tests/integration/; the messages the coordinator exchanges in tests/protocol/.
spingrasp_test(coordinator_grid_test SOURCES grid_test.cc DEPS spingrasp::coordinator LABELS coordinator)
spingrasp_test(coordinator_dispatcher_test SOURCES dispatcher_test.cc DEPS spingrasp::coordinator LABELS coordinator)
spingrasp_test(coordinator_prepare_table_test SOURCES prepare_table_test.cc DEPS spingrasp::coordinator LABELS coordinator)
