spingrasp_test(base_motion_test SOURCES base_motion_test.cc DEPS spingrasp::integration)
spingrasp_test(base_motion_step_limit_test SOURCES step_limit_test.cc DEPS spingrasp::integration TIMEOUT 300)
