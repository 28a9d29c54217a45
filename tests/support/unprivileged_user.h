// The user a test's child process runs as when it must not be able to write a folder: root writes any
// folder whatever its mode, so a test running as root has the child become `nobody`; any other user is
// already refused by a folder's mode, and the child stays that user.
#pragma once

#include <pwd.h>
#include <sys/types.h>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <string>

namespace spingrasp::testing {

struct UserIds {
  uid_t uid;
  gid_t gid;
};

// nobody's ids when this process is root (nullopt if it has no such user), else this process's own.
// Looked up before fork: getpwnam is not safe in the child of a threaded process.
inline std::optional<UserIds> UnprivilegedUser() {
  if (geteuid() != 0) return UserIds{geteuid(), getegid()};
  const passwd* nobody = getpwnam("nobody");
  if (nobody == nullptr) return std::nullopt;
  return UserIds{nobody->pw_uid, nobody->pw_gid};
}

// In the child: becomes `user` (the group first, which a non-root user may no longer change); false
// if either switch failed. Only the async-signal-safe calls setgid and setuid.
inline bool BecomeUser(const UserIds& user) {
  if (getegid() != user.gid && setgid(user.gid) != 0) return false;
  return geteuid() == user.uid || setuid(user.uid) == 0;
}

// A copy of `file` in `folder` (made if missing, mode 0755), readable and executable by every user:
// the checkout and the build may sit in a folder that only their owner can enter (mode 0700, as
// root's home is), which an unprivileged child could not reach. Returns the copy's path.
inline std::string CopyForAnyUser(const std::string& file, const std::string& folder) {
  namespace fs = std::filesystem;
  fs::create_directories(folder);
  fs::permissions(folder, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                              fs::perms::others_read | fs::perms::others_exec);
  const fs::path copy = fs::path(folder) / fs::path(file).filename();
  fs::copy_file(file, copy, fs::copy_options::overwrite_existing);
  fs::permissions(copy, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                            fs::perms::others_exec);
  return copy.string();
}

}  // namespace spingrasp::testing
