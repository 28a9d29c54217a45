spingrasp_test(base_motion_test SOURCES base_motion_test.cc DEPS spingrasp::integration)
