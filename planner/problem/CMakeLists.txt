# The planning problems: the approach and stabilisation NLPs over the dynamics and collision model, built
# from one kit (row_layout.h, nlp_rows.h), the tracking law, the stabilisation phase, the Servicer manoeuvre.
spingrasp_library(problem SOURCES approach_problem.cc tracking.cc stabilisation_problem.cc stabilisation_phase.cc
  servicer_maneuver.cc
  DEPS spingrasp::integration spingrasp::spline spingrasp::target spingrasp::collision spingrasp::solver spingrasp::model)
