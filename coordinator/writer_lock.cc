// The coordinator's exclusive writer lock (writer_lock.h).
#include "coordinator/writer_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <optional>
#include <sstream>

namespace spingrasp::coordinator {
namespace {

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return stamp;
}

std::string CanonicalPath(const std::string& path) {
  char resolved[PATH_MAX];
  return realpath(path.c_str(), resolved) != nullptr ? std::string(resolved) : path;
}

// The pid holding a flock on the file `fd` names, from /proc/locks ("1: FLOCK ADVISORY WRITE <pid>
// <major>:<minor>:<inode> 0 EOF"); the lock is local, so this finds the holder whatever path it used.
std::optional<long> FlockHolder(int fd) {
  struct stat st {};
  if (fstat(fd, &st) != 0) return std::nullopt;
  std::ostringstream id;
  id << std::hex << std::setfill('0') << std::setw(2) << major(st.st_dev) << ":" << std::setw(2) << minor(st.st_dev)
     << ":" << std::dec << st.st_ino;
  std::ifstream locks("/proc/locks");
  for (std::string line; std::getline(locks, line);) {
    std::istringstream fields(line);
    std::string index, kind, mode, access, file;
    long pid = 0;
    if (fields >> index >> kind >> mode >> access >> pid >> file && kind == "FLOCK" && file == id.str()) return pid;
  }
  return std::nullopt;
}

std::string ReadNote(const std::string& path) {
  std::ifstream in(path);
  std::string note;
  std::getline(in, note);
  return note;
}

}  // namespace

WriterLock::WriterLock(const std::string& db_path, const std::string& table) {
  fd_ = open(db_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw WriterLockError("cannot open the database file '" + db_path + "': " + std::strerror(errno));
  note_path_ = CanonicalPath(db_path) + ".lock";
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    const std::optional<long> holder = FlockHolder(fd_);
    close(fd_);
    fd_ = -1;
    if (error != EWOULDBLOCK) throw WriterLockError("cannot lock '" + db_path + "': " + std::strerror(error));
    // The note names the holder's table and start; it is the holder's only if it names its pid.
    const std::string note = ReadNote(note_path_);
    std::string who = holder ? "pid " + std::to_string(*holder) : std::string("holder unknown");
    if (holder && note.rfind(who + " ", 0) == 0) who = note;
    throw WriterLockError("'" + db_path + "' is being written by another coordinator (" + who +
                          "): one coordinator per database file, whatever path names it");
  }
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  const std::string note = "pid " + std::to_string(getpid()) + " on host " + host + " since " + UtcNow() +
                           ", table '" + table + "'\n";
  std::ofstream(note_path_, std::ios::trunc) << note;  // informative only: the lock holds without it
}

WriterLock::~WriterLock() {
  if (fd_ >= 0) close(fd_);  // releases the flock
}

}  // namespace spingrasp::coordinator
