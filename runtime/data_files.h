// Where the executables find the data files a command line names by a relative path (the scenario,
// the grid files): from the working directory first, as always, then in the data folders, so that an
// installed tree (cmake --install build --prefix P) and a build tree both run from any folder.
#pragma once

#include <string>
#include <vector>

namespace spingrasp::runtime {

/// The environment variable naming a data folder to search first (a tree laid out as the
/// repository: scenarios/, grids/, deploy/).
inline constexpr char kDataDirVariable[] = "SPINGRASP_DATA_DIR";

/// The data folders, in the order searched: $SPINGRASP_DATA_DIR when set; <the executable's
/// folder>/../share/spingrasp (an installed tree); the source tree, only for an executable that
/// runs from the build tree it was built into (an installed one must not find files its
/// installation lacks).
std::vector<std::string> DataDirectories();

/// `path` unchanged when it is absolute, empty or exists from the working directory; else the first
/// <data folder>/<path> that exists; else `path` unchanged, so that the caller's error names what
/// was asked for.
std::string FindDataFile(const std::string& path);

/// One line for --help: where a relative data path is looked up.
std::string DataFileHelp();

}  // namespace spingrasp::runtime
