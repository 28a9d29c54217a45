// The exit codes of every SpinGrasp executable, one table (docs/exit-codes.md says what each
// executable means by 0, 1 and 4). A supervisor relies on them: the systemd units never restart
// on 2 (running again does not help) and do restart on 3, 4 and 5.
#pragma once

namespace spingrasp::runtime {

inline constexpr int kExitOk = 0;        ///< success, as each executable defines it
inline constexpr int kExitNegative = 1;  ///< ran, but the outcome is negative (nothing feasible, a failed task)
inline constexpr int kExitBadInput = 2;  ///< bad arguments, input files or database file; nothing written
inline constexpr int kExitInternal = 3;  ///< DDS, SQLite I/O or locking, anything unexpected
inline constexpr int kExitStopped = 4;   ///< stopped before completion (a signal, a timeout)
inline constexpr int kExitStuck = 5;     ///< spingrasp-worker: a stuck attempt it could not re-execute after

}  // namespace spingrasp::runtime
