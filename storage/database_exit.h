// One exit code for a database file that is unusable, in every executable that opens one
// (spingrasp-coordinator, -daemon, -status, -plan, -evaluate): 2, bad input, which a supervisor
// does not restart (deploy/systemd), where it used to be 3 in some and 2 in others. Other database
// failures (I/O, a full disk, a lock held too long) stay internal: 3. docs/exit-codes.md.
#pragma once

#include <iostream>

#include "runtime/exit_codes.h"
#include "storage/errors.h"

namespace spingrasp::storage {

/// Runs body(); a StorageError that IsBadDatabaseFile prints `program: unusable database: what()`
/// and gives runtime::kExitBadInput; any other escapes unchanged.
template <typename Body>
int WithDatabaseExitCodes(const char* program, Body body) {
  try {
    return body();
  } catch (const StorageError& e) {
    if (!IsBadDatabaseFile(e)) throw;
    std::cerr << program << ": unusable database: " << e.what() << "\n";
    return runtime::kExitBadInput;
  }
}

}  // namespace spingrasp::storage
