// Structured log records for every SpinGrasp service (coordinator, worker, daemon, status): one
// record per line on stderr, each written with one write(2) so lines of concurrent processes and
// threads never mix. Two formats, chosen once per process (SetLogFormat, or SPINGRASP_LOG_FORMAT):
//   text: "<UTC time> <component>: <text>"  (the integration tests and deploy/run-local.sh read
//         these lines; keep their wording stable)
//   json: {"time":"<UTC time>","component":...,"level":...,"event":...,"msg":<text>,<fields>...}
// No DDS or SQLite dependency, so any executable can link it.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace spingrasp::logging {

enum class Format { kText, kJson };
enum class Level { kDebug, kInfo, kWarning, kError };

// "text" or "json"; throws std::invalid_argument naming the value otherwise.
Format ParseFormat(std::string_view name);
std::string_view ToString(Level level);
// The process-wide format; initially from SPINGRASP_LOG_FORMAT (unset or unknown: text).
void SetFormat(Format format);
Format CurrentFormat();

using FieldValue = std::variant<std::string, long long, double, bool>;
using Fields = std::vector<std::pair<std::string, FieldValue>>;

// One record. `event` is a stable machine name ("task_assigned"); `text` the human wording, which
// is the whole line in text format; `fields` appear only in json.
void Record(Level level, std::string_view component, std::string_view event, std::string_view text,
            const Fields& fields = {});

// An info record with event "message": the plain form for free text.
void LogLine(std::string_view component, std::string_view text);

// The text line Record would print at `time`: control characters of component and text written as
// \n, \r, \t or \xNN, so that one record is one line whatever a peer put into an id or a message.
std::string TextLine(std::string_view time, std::string_view component, std::string_view text);

// The JSON line Record would print for these arguments at `time` (exposed for tests).
std::string JsonLine(std::string_view time, Level level, std::string_view component, std::string_view event,
                     std::string_view text, const Fields& fields);

}  // namespace spingrasp::logging
