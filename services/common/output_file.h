// The output files of every executable that writes one (spingrasp --out, spingrasp-plan --csv/--svg,
// spingrasp-evaluate --csv/--plots, spingrasp-plot --out/--dir): checked before the work, so that a
// search of hours does not end in "cannot write", and written through a temporary file that is
// removed on every failure, so that nothing half-written or left over remains.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "runtime/atomic_file.h"

namespace spingrasp::services {

namespace output_file_internal {

inline std::string Folder(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

inline std::string Named(const std::string& option, const std::string& path) {
  return (option.empty() ? "" : option + " ") + "'" + path + "'";
}

// Creates and removes a file in `folder`: the one test of writability that also holds for root, a
// read-only mount and a full inode table.
inline void ProbeFolder(const std::string& folder, const std::string& what) {
  const std::string probe = folder + "/.spingrasp-probe." + std::to_string(getpid());
  const int fd = open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) throw std::invalid_argument(what + ": cannot create a file in '" + folder + "': " + std::strerror(errno));
  close(fd);
  unlink(probe.c_str());
}

}  // namespace output_file_internal

/// Throws std::invalid_argument "<option> '<path>': why" unless `path` can be written: its folder
/// exists and takes a new file, and the path itself is not a folder.
inline void CheckOutputFile(const std::string& path, const std::string& option) {
  using namespace output_file_internal;
  const std::string what = Named(option, path);
  if (path.empty()) throw std::invalid_argument(what + ": empty path");
  if (path.back() == '/') throw std::invalid_argument(what + ": names a folder, not a file");
  struct stat st {};
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw std::invalid_argument(what + ": is a folder");
  const std::string folder = Folder(path);
  if (stat(folder.c_str(), &st) != 0) {
    throw std::invalid_argument(what + ": folder '" + folder + "': " + std::strerror(errno));
  }
  if (!S_ISDIR(st.st_mode)) throw std::invalid_argument(what + ": '" + folder + "' is not a folder");
  ProbeFolder(folder, what);
}

/// Makes `dir` (and its parents) if missing and throws std::invalid_argument unless it takes files.
/// Returns the topmost folder it made ("" if none), for a caller to remove when its input then fails.
inline std::string CheckOutputFolder(const std::string& dir, const std::string& option) {
  using namespace output_file_internal;
  const std::string what = Named(option, dir);
  if (dir.empty()) throw std::invalid_argument(what + ": empty path");
  std::string partial, made;
  for (std::size_t i = 0; i <= dir.size(); ++i) {
    if (i < dir.size() && dir[i] != '/') continue;
    partial = dir.substr(0, i);
    if (partial.empty()) continue;
    if (mkdir(partial.c_str(), 0755) == 0) {
      if (made.empty()) made = partial;
    } else if (errno != EEXIST) {
      throw std::invalid_argument(what + ": cannot make folder '" + partial + "': " + std::strerror(errno));
    }
  }
  struct stat st {};
  if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) throw std::invalid_argument(what + ": is not a folder");
  ProbeFolder(dir, what);
  return made;
}

/// Writes `content` to `path` through a temporary file and a rename (runtime/atomic_file.h).
using runtime::WriteFileAtomically;

}  // namespace spingrasp::services
