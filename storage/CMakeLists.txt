# spingrasp::storage: the SQLite schema and the one class that talks to sqlite3. Knows nothing of the
# planner or DDS.
spingrasp_library(storage
  SOURCES database.cc errors.cc schema.cc
  DEPS SQLite::SQLite3 nlohmann_json::nlohmann_json)
