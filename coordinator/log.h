// The coordinator's and the workers' log records and wall clock: the shared structured log
// (services/common/log.h) under the names this module uses. Text-format lines are
// "<UTC time> <component>: <text>"; the integration tests and deploy/run-local.sh read them.
#pragma once

#include "services/common/log.h"

namespace spingrasp::coordinator {

using logging::LogLine;
using logging::UnixNow;

}  // namespace spingrasp::coordinator
