// The user a test's child process runs as when it must not be able to write a folder: root writes any
// folder whatever its mode, so a test running as root has the child become `nobody`; any other user is
// already refused by a folder's mode, and the child stays that user.
#pragma once

#include <pwd.h>
#include <sys/types.h>
#include <unistd.h>

#include <optional>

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

}  // namespace spingrasp::testing
