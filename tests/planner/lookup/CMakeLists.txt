# Tests of the look-up key, metric, nearest-entry search and grasp-time choice (no solves).
spingrasp_test(lookup_test SOURCES lookup_test.cc DEPS spingrasp::lookup spingrasp::search TIMEOUT 300)
