# Tests of the planning problems on the reference scenario.
spingrasp_test(stabilisation_test
  SOURCES stabilisation_test.cc
  DEPS spingrasp::problem spingrasp::model)
