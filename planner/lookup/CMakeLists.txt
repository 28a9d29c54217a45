# Online planning: the 4-D look-up key, its metric and nearest-entry search, and PlanOnline (grasp-time
# choice, warm-started approach solve, dense validation; the global search's starts as a fallback).
# No DDS, no SQLite: entries are plain structs.
spingrasp_library(lookup SOURCES lookup_key.cc online_planner.cc DEPS spingrasp::validation spingrasp::solver spingrasp::search)
