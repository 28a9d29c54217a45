# spingrasp::storage: the SQLite schema and the one class that talks to sqlite3 (database.h; in parts:
# connection.h, validation.h, the operations in database.cc), and the exit code of
# an unusable database file (database_exit.h). Knows nothing of the planner or DDS.
spingrasp_library(storage
  SOURCES connection.cc validation.cc database.cc errors.cc schema.cc entry_file.cc
  DEPS spingrasp::runtime SQLite::SQLite3 nlohmann_json::nlohmann_json)
