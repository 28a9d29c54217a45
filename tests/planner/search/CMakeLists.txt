spingrasp_test(search_test SOURCES search_test.cc DEPS spingrasp::search spingrasp::model TIMEOUT 900)
spingrasp_test(initial_guess_test SOURCES initial_guess_test.cc DEPS spingrasp::search spingrasp::model)
