# spingrasp::storage: the SQLite schema and the one class that talks to sqlite3, and the exit code of
# an unusable database file (database_exit.h). Knows nothing of the planner or DDS.
spingrasp_library(storage
  SOURCES database.cc errors.cc schema.cc
  DEPS spingrasp::runtime SQLite::SQLite3 nlohmann_json::nlohmann_json)
