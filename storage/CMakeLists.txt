# spingrasp::storage: the SQLite schema and Database (database.h), the one owner of the sqlite3
# connection, whose operations are split by concern: the catalog (catalog.h), the task queue
# (task_queue.h), the results (results.h) and the look-up reads (lookup_reads.h), on the shared
# reads (queries.h), the SQLite layer (connection.h) and the checks (validation.h); the entry files
# (entry_file.h) and the exit code of an unusable database file (database_exit.h). Knows nothing of
# the planner, DDS or the protocol.
spingrasp_library(storage
  SOURCES connection.cc validation.cc queries.cc types.cc catalog.cc task_queue.cc results.cc lookup_reads.cc
          database.cc errors.cc schema.cc entry_file.cc
  DEPS spingrasp::runtime SQLite::SQLite3 nlohmann_json::nlohmann_json)
