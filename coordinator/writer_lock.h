// One writer per database: the coordinator holds an exclusive lock (flock(2) on "<db>.lock", released
// by the kernel however the process ends, kill -9 included) for as long as it runs, and the file
// names the holder. A second coordinator on the same database is refused before it opens the
// database, with an error naming the first; it used to reset the first one's leases silently.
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
  // Takes the lock of `db_path` (creating "<db_path>.lock", whose folder must exist) and writes this
  // process's pid, host, start time and `table` into it. Throws WriterLockError naming the holder
  // when another process holds it, or the file when it cannot be made.
  WriterLock(const std::string& db_path, const std::string& table);
  ~WriterLock();
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace spingrasp::coordinator
