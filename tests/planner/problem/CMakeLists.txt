spingrasp_test(approach_test SOURCES approach_test.cc DEPS spingrasp::search spingrasp::model TIMEOUT 600)
