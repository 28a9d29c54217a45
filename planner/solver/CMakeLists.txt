# NLP interface and the Ipopt adapter (Ipopt headers stay inside this component), and KktLdl, the
# KKT systems' linear solver, which calls LAPACK's Bunch-Kaufman directly.
find_package(LAPACK REQUIRED)
spingrasp_library(solver SOURCES ipopt_adapter.cc kkt_ldl.cc row_screening.cc stall_rule.cc DEPS Eigen3::Eigen)
target_link_libraries(spingrasp_solver PRIVATE PkgConfig::IPOPT LAPACK::LAPACK)
