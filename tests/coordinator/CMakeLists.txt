# Unit tests of spingrasp::coordinator and spingrasp::task_codec (no DDS, in-memory SQLite). The
# processes over DDS are tested in tests/integration/.
if(TARGET spingrasp_coordinator)
  spingrasp_test(coordinator_grid_test SOURCES grid_test.cc DEPS spingrasp::coordinator LABELS coordinator)
  spingrasp_test(coordinator_dispatcher_test SOURCES dispatcher_test.cc DEPS spingrasp::coordinator LABELS coordinator)
  spingrasp_test(coordinator_task_codec_test SOURCES task_codec_test.cc DEPS spingrasp::task_codec LABELS coordinator)
endif()
