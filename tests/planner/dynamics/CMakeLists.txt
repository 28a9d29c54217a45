spingrasp_test(dynamics_test SOURCES dynamics_test.cc DEPS spingrasp::dynamics)
