# spingrasp::runtime: what every executable's process needs and nothing of the planner, DDS or
# SQLite: log records, the wall and steady clocks, the exit codes, the main() wrapper, the checked
# numeric options and number text. Every module above it links it instead of keeping its own.
spingrasp_library(runtime SOURCES log.cc clock.cc DEPS CLI11::CLI11)
