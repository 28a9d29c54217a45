// The reference scenario as the planner tests load it (once per test process), from the source tree
// that ctest names in SPINGRASP_SOURCE_DIR.
#pragma once

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "planner/model/scenario.h"

namespace spingrasp::testing {

inline const Scenario& ReferenceScenario() {
  static const Scenario s = [] {
    const char* root = std::getenv("SPINGRASP_SOURCE_DIR");
    if (root == nullptr) throw std::runtime_error("SPINGRASP_SOURCE_DIR is not set (run the test through ctest)");
    return LoadScenario(std::string(root) + "/scenarios/reference/scenario.yaml");
  }();
  return s;
}

}  // namespace spingrasp::testing
