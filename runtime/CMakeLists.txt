# spingrasp::runtime: what every executable's process needs and nothing of the planner, DDS or
# SQLite: log records, the wall and steady clocks, the exit codes, the main() wrapper, the checked
# numeric options and number text. Every module above it links it instead of keeping its own.
spingrasp_library(runtime SOURCES log.cc clock.cc DEPS CLI11::CLI11)
# spingrasp::strict_yaml: the strict reader of YAML input files (the scenario, the grid files), a
# library of its own so that the planner links yaml-cpp and this, not the process runtime above.
spingrasp_library(strict_yaml SOURCES strict_yaml.cc DEPS yaml-cpp)
