// The data-file lookup of data_files.h. The source and build folders are compiled in
// (runtime/CMakeLists.txt).
#include "runtime/data_files.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace spingrasp::runtime {
namespace {

namespace fs = std::filesystem;

// The folder of the running executable; empty when /proc/self/exe cannot be read.
fs::path ExecutableFolder() {
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  return error ? fs::path() : exe.parent_path();
}

// Whether `inner` is `outer` or below it (both made canonical where they exist).
bool IsWithin(const fs::path& inner, const fs::path& outer) {
  std::error_code error;
  const fs::path a = fs::weakly_canonical(inner, error);
  if (error) return false;
  const fs::path b = fs::weakly_canonical(outer, error);
  if (error) return false;
  auto i = a.begin();
  for (auto o = b.begin(); o != b.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == a.end() || *i != *o) return false;
  }
  return true;
}

}  // namespace

std::vector<std::string> DataDirectories() {
  std::vector<std::string> folders;
  if (const char* dir = std::getenv(kDataDirVariable); dir != nullptr && *dir != '\0') folders.emplace_back(dir);
  const fs::path exe_folder = ExecutableFolder();
  if (!exe_folder.empty()) {
    folders.push_back((exe_folder.parent_path() / "share" / "spingrasp").string());
#if defined(SPINGRASP_SOURCE_TREE) && defined(SPINGRASP_BUILD_TREE)
    if (IsWithin(exe_folder, SPINGRASP_BUILD_TREE)) folders.emplace_back(SPINGRASP_SOURCE_TREE);
#endif
  }
  return folders;
}

std::string FindDataFile(const std::string& path) {
  if (path.empty()) return path;
  const fs::path p(path);
  std::error_code error;
  if (p.is_absolute() || fs::exists(p, error)) return path;
  for (const std::string& folder : DataDirectories()) {
    const fs::path candidate = fs::path(folder) / p;
    if (fs::exists(candidate, error)) return candidate.string();
  }
  return path;
}

std::string DataFileHelp() {
  return std::string("A relative --scenario or --grid that does not exist from the working directory is looked up in $") +
         kDataDirVariable + ", then in <prefix>/share/spingrasp beside an installed executable's bin/ (or the source "
         "tree of a build-tree executable).";
}

}  // namespace spingrasp::runtime
