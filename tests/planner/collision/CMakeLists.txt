# Tests of the collision model: pairwise signed distances and the world query with gradients.
spingrasp_test(shape_distance_test
  SOURCES shape_distance_test.cc
  DEPS spingrasp::collision)
spingrasp_test(collision_world_test
  SOURCES collision_world_test.cc
  DEPS spingrasp::collision)
# On the reference scenario: needs the loader, so only when planner/model is part of the build.
if(TARGET spingrasp::model)
  spingrasp_test(collision_reference_test
    SOURCES reference_scenario_test.cc
    DEPS spingrasp::collision spingrasp::target spingrasp::model)
endif()
