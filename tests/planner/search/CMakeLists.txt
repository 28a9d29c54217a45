spingrasp_test(search_test SOURCES search_test.cc DEPS spingrasp::search spingrasp::model TIMEOUT 900)
