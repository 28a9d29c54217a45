spingrasp_test(dynamics_test SOURCES dynamics_test.cc DEPS spingrasp::dynamics)
spingrasp_test(joint_power_test SOURCES joint_power_test.cc DEPS spingrasp::dynamics)
