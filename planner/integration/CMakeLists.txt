# Base-motion integration from momentum conservation (Boost.Odeint dopri5, plus a frozen-step replay).
spingrasp_library(integration SOURCES base_motion.cc DEPS spingrasp::dynamics Boost::headers)
