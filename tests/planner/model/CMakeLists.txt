# Tests of planner/model: SHA-256 vectors, the reference scenario's invariants, loader errors.
spingrasp_test(model_sha256_test SOURCES sha256_test.cc DEPS spingrasp::model)
spingrasp_test(model_reference_scenario_test SOURCES reference_scenario_test.cc DEPS spingrasp::model)
spingrasp_test(model_loader_errors_test SOURCES loader_errors_test.cc DEPS spingrasp::model)
spingrasp_test(model_urdf_loader_test SOURCES urdf_loader_test.cc DEPS spingrasp::model)
spingrasp_test(model_loader_bounds_test SOURCES loader_bounds_test.cc DEPS spingrasp::model)
