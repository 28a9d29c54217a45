// The catalog: scenarios (by content hash) and tables (their spec, status and, created with them, one
// pending task per grid point).
// Internal to storage/: Database (database.h) forwards to it, and documents each operation. It holds
// no state of its own, only the connection it is given, so Database builds one per call on its one
// connection.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "storage/connection.h"
#include "storage/types.h"

namespace spingrasp::storage::internal {

class Catalog {
 public:
  explicit Catalog(Connection& connection) : connection_(connection) {}

  void PutScenario(const std::string& hash, const std::string& name, const std::string& content);
  std::optional<Scenario> GetScenario(const std::string& hash);
  std::int64_t CreateTable(const TableSpec& spec, const std::vector<GridPoint>& points);
  TableInfo ResumeTable(const TableSpec& spec);
  std::optional<TableInfo> FindTable(const std::string& name);
  std::vector<TableInfo> ListTables();
  void SetTableStatus(std::int64_t table_id, TableStatus status);

 private:
  Connection& connection_;
};

}  // namespace spingrasp::storage::internal
