# Collision model: boxes and capsules from the scenario, per-pair signed distance (closed forms:
# segment-segment, separating axes; FCL GST_LIBCCD as a cross-check path) with witness points,
# normals and gradients. Uses only the structs of planner/model/scenario.h (header), so it does not
# link the loader.
spingrasp_library(collision SOURCES shape_distance.cc box_distance.cc collision_world.cc
  DEPS spingrasp::dynamics fcl)
