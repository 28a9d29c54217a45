# Unit tests of spingrasp::coordinator and spingrasp::task_codec (no DDS, in-memory SQLite). The
# processes over DDS are tested in tests/integration/.
if(TARGET spingrasp_coordinator)
  spingrasp_test(coordinator_grid_test SOURCES grid_test.cc DEPS spingrasp::coordinator LABELS coordinator)
  spingrasp_test(coordinator_dispatcher_test SOURCES dispatcher_test.cc DEPS spingrasp::coordinator LABELS coordinator)
  # Links the coordinator too: the decoding of a TaskResult into storage rows (StartRowsOf) and the
  # table spec PrepareTable makes are the other half of what task_codec encodes.
  spingrasp_test(coordinator_task_codec_test SOURCES task_codec_test.cc DEPS spingrasp::coordinator LABELS coordinator)
endif()
