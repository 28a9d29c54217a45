spingrasp_test(approach_test SOURCES approach_test.cc DEPS spingrasp::search spingrasp::model TIMEOUT 600)
spingrasp_test(stabilisation_test SOURCES stabilisation_test.cc DEPS spingrasp::problem spingrasp::model TIMEOUT 600)
spingrasp_test(tracking_step_limit_test SOURCES tracking_step_limit_test.cc DEPS spingrasp::problem spingrasp::model TIMEOUT 300)
spingrasp_test(evaluation_failure_test SOURCES evaluation_failure_test.cc DEPS spingrasp::problem spingrasp::model TIMEOUT 300)
