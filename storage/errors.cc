// Message formatting of SqliteError (the only place that turns a sqlite3 result code into text).
#include "storage/errors.h"

#include <sqlite3.h>

namespace spingrasp::storage {
namespace {

std::string Describe(int extended_code, const std::string& sqlite_message, const std::string& sql,
                     const std::string& context) {
  std::string text = context + ": " + sqlite_message + " (" + sqlite3_errstr(extended_code) +
                     ", code " + std::to_string(extended_code) + ")";
  if (!sql.empty()) text += " [SQL: " + sql + "]";
  return text;
}

}  // namespace

SqliteError::SqliteError(int code, int extended_code, std::string sqlite_message, std::string sql,
                         const std::string& context)
    : StorageError(Describe(extended_code, sqlite_message, sql, context)),
      code_(code),
      extended_code_(extended_code),
      sqlite_message_(std::move(sqlite_message)),
      sql_(std::move(sql)) {}

bool IsBadDatabaseFile(const StorageError& e) {
  if (dynamic_cast<const SchemaError*>(&e) != nullptr || dynamic_cast<const CorruptRowError*>(&e) != nullptr) {
    return true;
  }
  const auto* sqlite = dynamic_cast<const SqliteError*>(&e);
  return sqlite != nullptr &&
         (sqlite->code() == SQLITE_NOTADB || sqlite->code() == SQLITE_CORRUPT || sqlite->code() == SQLITE_CANTOPEN);
}

}  // namespace spingrasp::storage
