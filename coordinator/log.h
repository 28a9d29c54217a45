// One-line log records for the coordinator and the workers: "<UTC time> <component>: <text>" on
// stderr, each written with one write(2) so lines of concurrent processes and threads never mix.
// The integration tests and deploy/run-local.sh read these lines; keep their wording stable.
#pragma once

#include <string>
#include <string_view>

namespace spingrasp::coordinator {

void LogLine(std::string_view component, std::string_view text);

// Wall clock as unix seconds (CLOCK_REALTIME): lease deadlines and message timestamps.
double UnixNow();

}  // namespace spingrasp::coordinator
