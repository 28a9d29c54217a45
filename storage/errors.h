// Exception types of spingrasp::storage. Bad argument values (NaN, negative counts, empty names) throw
// std::invalid_argument naming the field; the types below are about the database itself.
#pragma once

#include <stdexcept>
#include <string>

namespace spingrasp::storage {

// Base of every database-level failure.
class StorageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A sqlite3 call returned an error. what() = "<context>: <sqlite message> (<code name>) [SQL: ...]".
class SqliteError : public StorageError {
 public:
  SqliteError(int code, int extended_code, std::string sqlite_message, std::string sql,
              const std::string& context);
  int code() const { return code_; }                    // Primary result code, e.g. SQLITE_BUSY.
  int extended_code() const { return extended_code_; }  // e.g. SQLITE_CONSTRAINT_PRIMARYKEY.
  const std::string& sqlite_message() const { return sqlite_message_; }
  const std::string& sql() const { return sql_; }  // Empty when the failing call had no statement.

 private:
  int code_;
  int extended_code_;
  std::string sqlite_message_;
  std::string sql_;
};

// The file is not a SpinGrasp database, or its schema version is one this build cannot use.
class SchemaError : public StorageError {
 public:
  using StorageError::StorageError;
};

// Stored data disagrees with the request: a scenario hash with other content, a table resumed with a
// different spec, a table created twice.
class ConflictError : public StorageError {
 public:
  using StorageError::StorageError;
};

// A stored row fails its own check, so the file was altered outside SpinGrasp: a scenario whose
// content does not parse or does not hash to its key, a table naming a scenario the file lacks.
class CorruptRowError : public StorageError {
 public:
  using StorageError::StorageError;
};

// A write was attempted on a connection opened read-only.
class ReadOnlyError : public StorageError {
 public:
  using StorageError::StorageError;
};

// True when `e` says the database FILE is unusable, so that running again will not help: not a
// SpinGrasp database or of a newer schema (SchemaError), a row altered outside SpinGrasp
// (CorruptRowError), SQLite's "file is not a database"
// (SQLITE_NOTADB) or "database disk image is malformed" (SQLITE_CORRUPT), or a file that cannot be
// opened (SQLITE_CANTOPEN: missing, or a folder). Every executable exits 2 for these and 3 for any
// other StorageError (docs/exit-codes.md).
bool IsBadDatabaseFile(const StorageError& e);

}  // namespace spingrasp::storage
