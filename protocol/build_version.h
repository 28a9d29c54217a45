// The build's version string, which every table message carries and both sides compare.
#pragma once

#include <string>

namespace spingrasp::protocol {

// CMake SPINGRASP_BUILD_VERSION, default "<project version>+wire<N>" (protocol/CMakeLists.txt).
// Coordinator and worker refuse each other's tasks and results when it differs: start seeds and
// solver behaviour are only reproducible on the same build.
const std::string& BuildVersion();

}  // namespace spingrasp::protocol
