# Tests of SolveNlp (the Ipopt adapter) and its row screening on small analytic problems: no scenario, no dynamics.
spingrasp_test(solver_test SOURCES solver_test.cc DEPS spingrasp::solver TIMEOUT 120)
spingrasp_test(row_screening_test SOURCES row_screening_test.cc DEPS spingrasp::solver TIMEOUT 120)
spingrasp_test(kkt_ldl_test SOURCES kkt_ldl_test.cc DEPS spingrasp::solver TIMEOUT 120)
