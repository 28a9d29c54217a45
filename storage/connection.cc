// The SQLite connection's helpers (connection.h).
#include "storage/connection.h"

#include <sys/stat.h>

namespace spingrasp::storage::internal {
namespace {

constexpr char kSqlQueryOnlyOn[] = "PRAGMA query_only = ON";
constexpr char kSqlForeignKeysOnForReopen[] = "PRAGMA foreign_keys = ON";

}  // namespace

bool FileExists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

void LeaveImmutableIfWritten(Connection& connection) {
  if (!FileExists(connection.path + "-wal")) return;
  connection.OpenHandle(false);
  connection.Exec(kSqlQueryOnlyOn);
  connection.Exec(kSqlForeignKeysOnForReopen);
}

}  // namespace spingrasp::storage::internal
