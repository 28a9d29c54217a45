// The main() of every executable: one mapping of what escapes the program's body to the exit codes
// of runtime/exit_codes.h, and one command-line parse whose errors are bad arguments too.
// - RunMain (spingrasp, spingrasp-daemon, -plan, -evaluate, -plot): std::invalid_argument and the
//   BadInput types give 2, any other exception 3; codes of their own (1, 4) the body returns.
// - RunServiceMain (spingrasp-coordinator, -worker, -status), as their --help and deploy/systemd
//   document them (bad input, 2, is never restarted; internal, 3, is): whatever escapes the body is
//   internal, std::invalid_argument too, because these bodies answer bad arguments and input files
//   with 2 where they read them, so one thrown later (from the DDS loop) is not the operator's input;
//   and an error of the transport (dds::DdsError) says so ("program: DDS error: what()").
#pragma once

#include <exception>
#include <iostream>
#include <optional>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "runtime/exit_codes.h"
#include "runtime/option_check.h"

namespace spingrasp::runtime {

namespace cli_main_internal {

template <typename Body>
int CatchBadInput(const char*, Body& body) {
  return body();
}

// One try block per type: `program: what()` on stderr and kExitBadInput.
template <typename Error, typename... More, typename Body>
int CatchBadInput(const char* program, Body& body) {
  try {
    return CatchBadInput<More...>(program, body);
  } catch (const Error& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace cli_main_internal

/// Returns body()'s exit code. std::invalid_argument and the BadInput types (e.g. storage::SchemaError)
/// that escape it print `program: what()` and give kExitBadInput; any other std::exception prints
/// `program: internal error: what()` and gives kExitInternal.
template <typename... BadInput, typename Body>
int RunMain(const char* program, Body body) {
  try {
    return cli_main_internal::CatchBadInput<std::invalid_argument, BadInput...>(program, body);
  } catch (const std::exception& e) {
    std::cerr << program << ": internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}

/// Returns body()'s exit code; everything that escapes it is kExitInternal: a TransportError prints
/// `program: <transport_name> error: what()`, anything else `program: internal error: what()`.
template <typename TransportError, typename Body>
int RunServiceMain(const char* program, const char* transport_name, Body body) {
  return RunMain(program, [&]() -> int {
    try {
      return body();
    } catch (const TransportError& e) {
      std::cerr << program << ": " << transport_name << " error: " << e.what() << "\n";
    } catch (const std::invalid_argument& e) {
      std::cerr << program << ": internal error: " << e.what() << "\n";
    }
    return kExitInternal;
  });
}

/// Parses the command line. nullopt: parsed, go on. Otherwise the exit code, once CLI11 has printed
/// what it prints: --help gives 0, a bad command line kExitBadInput (not CLI11's own codes). A numeric
/// option without the common checker (option_check.h) throws std::logic_error first, whatever argv.
inline std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  CheckEveryNumberIsChecked(app);
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
}

}  // namespace spingrasp::runtime
