# Tests of SolveNlp (the Ipopt adapter) on small analytic problems: no scenario, no dynamics.
spingrasp_test(solver_test SOURCES solver_test.cc DEPS spingrasp::solver TIMEOUT 120)
