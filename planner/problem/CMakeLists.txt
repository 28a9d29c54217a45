# The planning problems: approach (and, later, stabilisation) NLPs over the dynamics and collision model.
spingrasp_library(problem SOURCES approach_problem.cc tracking.cc stabilisation_problem.cc stabilisation_phase.cc
  servicer_maneuver.cc
  DEPS spingrasp::integration spingrasp::spline spingrasp::target spingrasp::collision spingrasp::solver spingrasp::model)
