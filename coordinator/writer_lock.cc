// The coordinator's exclusive writer lock (writer_lock.h).
#include "coordinator/writer_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace spingrasp::coordinator {
namespace {

std::string ReadAll(int fd) {
  std::string text;
  char buffer[512];
  if (lseek(fd, 0, SEEK_SET) != 0) return text;
  for (ssize_t n; (n = read(fd, buffer, sizeof buffer)) > 0;) text.append(buffer, static_cast<std::size_t>(n));
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return stamp;
}

}  // namespace

WriterLock::WriterLock(const std::string& db_path, const std::string& table) : path_(db_path + ".lock") {
  fd_ = open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw WriterLockError("cannot create the writer lock '" + path_ + "': " + std::strerror(errno));
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    const std::string holder = ReadAll(fd_);
    close(fd_);
    fd_ = -1;
    if (error == EWOULDBLOCK) {
      throw WriterLockError("'" + db_path + "' is being written by another coordinator (" +
                            (holder.empty() ? std::string("holder not recorded yet") : holder) + ", lock " + path_ +
                            "): one coordinator per database");
    }
    throw WriterLockError("cannot lock '" + path_ + "': " + std::strerror(error));
  }
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  const std::string holder = "pid " + std::to_string(getpid()) + " on host " + host + " since " + UtcNow() +
                             ", table '" + table + "'\n";
  if (ftruncate(fd_, 0) != 0 || pwrite(fd_, holder.data(), holder.size(), 0) != static_cast<ssize_t>(holder.size())) {
    // The lock holds without its note; a second coordinator is still refused, only less informatively.
  }
}

WriterLock::~WriterLock() {
  if (fd_ >= 0) close(fd_);  // releases the flock; the file stays (removing it would race a new holder)
}

}  // namespace spingrasp::coordinator
