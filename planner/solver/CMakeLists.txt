# NLP interface and the Ipopt adapter (Ipopt headers stay inside this component).
spingrasp_library(solver SOURCES ipopt_adapter.cc kkt_ldl.cc row_screening.cc stall_rule.cc DEPS Eigen3::Eigen)
target_link_libraries(spingrasp_solver PRIVATE PkgConfig::IPOPT)
