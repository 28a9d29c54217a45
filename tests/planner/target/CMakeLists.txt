# Tests of the Target's flat spin, principal axes and Cardan orientation.
spingrasp_test(target_motion_test
  SOURCES target_motion_test.cc
  DEPS spingrasp::target Boost::headers)
