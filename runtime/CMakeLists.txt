# spingrasp::runtime: what every executable's process needs and nothing of the planner, DDS or
# SQLite: log records, the wall and steady clocks, the exit codes, the main() wrapper, the checked
# numeric options and number text, where the data files are. Every module above it links it instead
# of keeping its own.
spingrasp_library(runtime SOURCES log.cc clock.cc data_files.cc DEPS CLI11::CLI11)
# The data-file lookup falls back on the source tree for executables that run from this build tree.
set_source_files_properties(data_files.cc PROPERTIES COMPILE_DEFINITIONS
  "SPINGRASP_SOURCE_TREE=\"${PROJECT_SOURCE_DIR}\";SPINGRASP_BUILD_TREE=\"${PROJECT_BINARY_DIR}\"")
# spingrasp::strict_yaml: the strict reader of YAML input files (the scenario, the grid files), a
# library of its own so that the planner links yaml-cpp and this, not the process runtime above.
spingrasp_library(strict_yaml SOURCES strict_yaml.cc DEPS yaml-cpp)
