# Free-floating multibody model and rigid-body algorithms (templated; double and AdScalar).
spingrasp_library(dynamics SOURCES multibody_model.cc joint_direction_inertia.cc base_twist_sensitivity.cc joint_power.cc DEPS Eigen3::Eigen)
