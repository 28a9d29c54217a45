// Writing a file whole or not at all: through a temporary file beside it, fsync and a rename, so that
// a reader never sees half a file and a failure leaves nothing behind. Every writer of an output or
// data file uses it (the executables' outputs, entry files, grid files).
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

namespace spingrasp::runtime {

/// Writes `content` to `path` through `<path>.tmp.<pid>` and a rename, so that a reader never sees
/// half a file; on any failure the temporary is removed and std::invalid_argument names the path.
inline void WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  const auto fail = [&](const std::string& why) {
    const int saved = errno;
    unlink(tmp.c_str());
    throw std::invalid_argument("cannot write '" + path + "': " + why + (saved ? std::string(": ") + std::strerror(saved) : ""));
  };
  errno = 0;
  const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) fail("cannot create '" + tmp + "'");
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = write(fd, content.data() + written, content.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      close(fd);
      fail("write failed");
    }
    written += static_cast<std::size_t>(n);
  }
  if (fsync(fd) != 0) {
    close(fd);
    fail("fsync failed");
  }
  if (close(fd) != 0) fail("close failed");
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("rename failed");
}

}  // namespace spingrasp::runtime
