# Scenario model: URDF (urdfdom) + scenario YAML (yaml-cpp) -> Scenario; the content bundle and its SHA-256.
spingrasp_library(model
  SOURCES scenario.cc scenario_bundle.cc sha256.cc urdf_loader.cc
  DEPS spingrasp::dynamics spingrasp::strict_yaml urdfdom::urdfdom_model yaml-cpp)
