# B-spline joint trajectories and their parameter layouts (approach, stabilisation).
spingrasp_library(spline
  SOURCES bspline.cc joint_spline_layout.cc
  DEPS Eigen3::Eigen)
