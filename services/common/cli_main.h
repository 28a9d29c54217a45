// The main() of the services/ executables (spingrasp, spingrasp-daemon, -plan, -evaluate, -plot): one
// mapping of what escapes the program's body to the exit codes their header comments and --help give
// (2 bad arguments or input, 3 internal error; codes of their own, such as 1 or 4, the body returns),
// and one command-line parse whose errors are bad arguments too.
#pragma once

#include <exception>
#include <iostream>
#include <optional>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "services/common/option_check.h"

namespace spingrasp::services {

inline constexpr int kExitBadInput = 2;  ///< bad arguments or input files
inline constexpr int kExitInternal = 3;  ///< any other exception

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

/// Parses the command line. nullopt: parsed, go on. Otherwise the exit code, once CLI11 has printed
/// what it prints: --help gives 0, a bad command line kExitBadInput (not CLI11's own codes). A numeric
/// option without the common checker (option_check.h) throws std::logic_error first, whatever argv.
inline std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  CheckEveryNumberIsChecked(app);
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitBadInput;
  }
}

}  // namespace spingrasp::services
