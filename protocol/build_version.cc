// The build version, fixed at compile time by protocol/CMakeLists.txt.
#include "protocol/build_version.h"

#ifndef SPINGRASP_BUILD_VERSION
#error "SPINGRASP_BUILD_VERSION must be defined by protocol/CMakeLists.txt"
#endif

namespace spingrasp::protocol {

const std::string& BuildVersion() {
  static const std::string version = SPINGRASP_BUILD_VERSION;
  return version;
}

}  // namespace spingrasp::protocol
