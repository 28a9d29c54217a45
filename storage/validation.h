// Storage's checks of what a caller passes (std::invalid_argument naming the operation and the
// field) and of what it reads back (StorageError: the file was edited or damaged), and the encodings
// of values as SQLite stores them (JSON text, 64-bit seeds), internal to storage/. Every check runs
// before a transaction starts, so a refused call writes nothing.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "storage/connection.h"
#include "storage/types.h"

namespace spingrasp::storage::internal {

// A double as text that reads back bit-identical (17 significant digits).
std::string Number(double value);
[[noreturn]] void Invalid(std::string_view operation, const std::string& message);
void RequireFinite(std::string_view operation, const std::string& field, double value);
void RequireNonNegative(std::string_view operation, const std::string& field, double value);
void RequireNonEmpty(std::string_view operation, const std::string& field, const std::string& value);
void RequireMaxAttempts(std::string_view operation, int max_attempts);
void RequireFiniteJson(std::string_view operation, const std::string& field, const nlohmann::json& value);

// Canonical text (nlohmann sorts object keys); throws for invalid UTF-8 strings.
std::string DumpJson(std::string_view operation, const std::string& field, const nlohmann::json& value);
// A JSON array of finite numbers. nlohmann writes doubles so that they read back bit-identical.
std::string DumpVector(std::string_view operation, const std::string& field, const std::vector<double>& values);
// Reading back what this class wrote; anything else means the file was edited or damaged.
nlohmann::json ParseJson(const Connection& connection, const std::string& field, const std::string& text);
std::vector<double> ParseVector(const Connection& connection, const std::string& field, const std::string& text);

// 64-bit seeds are stored as the int64 with the same bits (SQLite integers are signed).
std::int64_t SeedToSql(std::uint64_t seed);
std::uint64_t SeedFromSql(std::int64_t value);

// A start's status as a caller passes it (std::invalid_argument, `row` e.g. "starts[2]") and as a read
// finds it (StorageError, naming the task and start), each naming the column and the value.
enum class StatusField { kApproach, kStabilisation };
void RequireStatus(std::string_view operation, const std::string& row, StatusField field, const std::string& value);
void RequireStoredStatus(const Connection& connection, StatusField field, const std::string& value,
                         std::int64_t task_id, int start_index);

TableStatus ParseTableStatus(const Connection& connection, const std::string& text);
TaskState ParseTaskState(const Connection& connection, const std::string& text);

void ValidateSpec(std::string_view operation, const TableSpec& spec);
void ValidatePoints(std::string_view operation, const std::vector<GridPoint>& points);

// The JSON text of one start row, computed (and validated) before the transaction.
struct EncodedStart {
  std::string p1;
  std::optional<std::string> p3;
};
std::vector<EncodedStart> ValidateStarts(std::string_view operation, const std::vector<StartRow>& rows);
// The start indices of one task's result, rows already through ValidateStarts (distinct, >= 0):
// 0 .. starts_per_task-1 once each; with search_passes 2 also, only if none of those is feasible,
// starts_per_task .. 2 x starts_per_task-1 once each (the second pass). Anything else throws.
void ValidateResultShape(std::string_view operation, const std::vector<StartRow>& rows, int starts_per_task,
                         int search_passes);

}  // namespace spingrasp::storage::internal
