# Tests of the B-spline joint trajectories and their parameter layouts.
spingrasp_test(spline_test
  SOURCES bspline_test.cc
  DEPS spingrasp::spline GTest::gmock)
