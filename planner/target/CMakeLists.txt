# Target motion: principal axes, Cardan-angle orientation with R_pre, closed-form flat spin.
# Uses only the TargetSpec struct of planner/model/scenario.h (header), so it does not link the loader.
spingrasp_library(target SOURCES target_orientation.cc target_motion.cc DEPS spingrasp::dynamics)
