// The main() of spingrasp-coordinator, spingrasp-worker and spingrasp-status: services::RunMain
// (services/common/cli_main.h) with the two ways these differ from the services/ executables, kept
// as their --help and deploy/systemd document them (bad input, 2, is never restarted; internal, 3, is):
// - whatever escapes the body is internal (3), std::invalid_argument too: the bodies answer bad
//   arguments and input files with 2 where they read them, so one thrown later (from the DDS loop)
//   is not the operator's input;
// - a DDS error says so ("program: DDS error: what()").
// Header-only: spingrasp-status does not link spingrasp::coordinator.
#pragma once

#include <iostream>
#include <stdexcept>

#include "proto/dds.h"
#include "services/common/cli_main.h"

namespace spingrasp::coordinator {

template <typename Body>
int RunServiceMain(const char* program, Body body) {
  return services::RunMain(program, [&]() -> int {
    try {
      return body();
    } catch (const dds::DdsError& e) {
      std::cerr << program << ": DDS error: " << e.what() << "\n";
    } catch (const std::invalid_argument& e) {
      std::cerr << program << ": internal error: " << e.what() << "\n";
    }
    return services::kExitInternal;
  });
}

}  // namespace spingrasp::coordinator
