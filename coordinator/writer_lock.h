// One writer per database: the coordinator holds an exclusive flock(2) on the database file itself
// (released by the kernel however the process ends, kill -9 included) for as long as it runs. The
// lock belongs to the file, not to the name: a hard link or a symlink to the same file meets the same
// lock, where a lock file next to each name let two coordinators write one database through two
// paths (each path with its own SQLite -wal, so they lost each other's rows). A second coordinator is
// refused before it opens the database, with an error naming the first.
#pragma once

#include <stdexcept>
#include <string>

namespace spingrasp::coordinator {

class WriterLockError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class WriterLock {
 public:
  // Takes the lock of the database file `db_path` (creating it empty if missing; its folder must
  // exist) and writes this process's pid, host, start time and `table` into the note
  // "<db_path's canonical path>.lock". Throws WriterLockError naming the holder when another process
  // holds it, or the file when it cannot be opened (a folder, no permission).
  WriterLock(const std::string& db_path, const std::string& table);
  // Must outlive every SQLite connection of this process to the file: closing any descriptor of a
  // file drops the process's POSIX locks on it, SQLite's included.
  ~WriterLock();
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;

  const std::string& note_path() const { return note_path_; }

 private:
  std::string note_path_;
  int fd_ = -1;
};

}  // namespace spingrasp::coordinator
