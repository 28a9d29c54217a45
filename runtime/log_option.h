// The --log-format option that every service executable takes (coordinator, worker, daemon): one
// definition of its help text and its effect, applied while the command line is parsed.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "runtime/log.h"

namespace spingrasp::logging {

inline void AddLogFormatOption(CLI::App& app) {
  app.add_option_function<std::string>(
         "--log-format", [](const std::string& name) { SetFormat(ParseFormat(name)); },
         "log records on stderr: text (\"<UTC time> <component>: <text>\") or json (one object per line: "
         "time, component, level, event, msg, fields); default: $SPINGRASP_LOG_FORMAT, else text")
      ->check(CLI::IsMember({"text", "json"}));
}

}  // namespace spingrasp::logging
