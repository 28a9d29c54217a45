spingrasp_test(continuity_test SOURCES continuity_test.cc DEPS spingrasp::validation spingrasp::search spingrasp::model TIMEOUT 600)
spingrasp_test(servicer_maneuver_test SOURCES servicer_maneuver_test.cc DEPS spingrasp::validation spingrasp::problem spingrasp::model TIMEOUT 600)
spingrasp_test(fixed_base_test SOURCES fixed_base_test.cc DEPS spingrasp::validation spingrasp::search spingrasp::model TIMEOUT 600)
spingrasp_test(validator_test SOURCES validator_test.cc DEPS spingrasp::validation spingrasp::search spingrasp::model TIMEOUT 600)
