# Dense re-simulation of a manoeuvre and the validator that decides "feasible".
spingrasp_library(validation SOURCES maneuver.cc complete_maneuver.cc independent_check.cc de_boor.cc support_distance.cc trajectory_file.cc DEPS spingrasp::problem spingrasp::collision)
