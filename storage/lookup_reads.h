// The look-up reads: one entry per done grid point with a feasible start, by the views lookup
// (best margin) and lookup_first_found, for the daemon and the entry-file export.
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

class LookupReads {
 public:
  explicit LookupReads(Connection& connection) : connection_(connection) {}

  std::vector<LookupEntry> LookupEntries(std::int64_t table_id, LookupRule rule, std::vector<std::string>* skipped);

 private:
  Connection& connection_;
};

}  // namespace spingrasp::storage::internal
