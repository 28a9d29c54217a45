// Log records in text or JSON lines.
#include "runtime/log.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <stdexcept>

#include "runtime/text_format.h"

namespace spingrasp::logging {
namespace {

Format FormatFromEnvironment() {
  const char* v = std::getenv("SPINGRASP_LOG_FORMAT");
  return v != nullptr && std::string_view(v) == "json" ? Format::kJson : Format::kText;
}

std::atomic<Format>& FormatSetting() {
  static std::atomic<Format> format{FormatFromEnvironment()};
  return format;
}

std::string UtcStamp() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const int millis = static_cast<int>(
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char stamp[96];  // ample for any int values snprintf may be asked to print
  std::snprintf(stamp, sizeof stamp, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900, utc.tm_mon + 1,
                utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec, millis);
  return stamp;
}

void AppendJsonString(std::string& out, std::string_view s) {
  out += '"';
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

void AppendEscapedText(std::string& out, std::string_view s) { out += runtime::Printable(s); }

void AppendValue(std::string& out, const FieldValue& v) {
  if (const auto* s = std::get_if<std::string>(&v)) {
    AppendJsonString(out, *s);
  } else if (const auto* i = std::get_if<long long>(&v)) {
    out += std::to_string(*i);
  } else if (const auto* d = std::get_if<double>(&v)) {
    if (!std::isfinite(*d)) {
      out += "null";  // JSON has no NaN or infinity
    } else {
      char buffer[40];
      std::snprintf(buffer, sizeof buffer, "%.17g", *d);
      out += buffer;
    }
  } else {
    out += std::get<bool>(v) ? "true" : "false";
  }
}

void WriteAll(const std::string& line) {
  // Best effort: a log line that cannot be written is not worth failing a task over.
  const char* p = line.data();
  size_t left = line.size();
  while (left > 0) {
    const ssize_t n = write(STDERR_FILENO, p, left);
    if (n <= 0) break;
    p += n;
    left -= static_cast<size_t>(n);
  }
}

}  // namespace

Format ParseFormat(std::string_view name) {
  if (name == "text") return Format::kText;
  if (name == "json") return Format::kJson;
  throw std::invalid_argument("log format must be 'text' or 'json', got '" + std::string(name) + "'");
}

std::string_view ToString(Level level) {
  switch (level) {
    case Level::kDebug: return "debug";
    case Level::kInfo: return "info";
    case Level::kWarning: return "warning";
    case Level::kError: return "error";
  }
  return "info";
}

void SetFormat(Format format) { FormatSetting().store(format); }
Format CurrentFormat() { return FormatSetting().load(); }

std::string JsonLine(std::string_view time, Level level, std::string_view component, std::string_view event,
                     std::string_view text, const Fields& fields) {
  std::string line = "{\"time\":";
  AppendJsonString(line, time);
  line += ",\"component\":";
  AppendJsonString(line, component);
  line += ",\"level\":";
  AppendJsonString(line, ToString(level));
  line += ",\"event\":";
  AppendJsonString(line, event);
  line += ",\"msg\":";
  AppendJsonString(line, text);
  for (const auto& [key, value] : fields) {
    line += ',';
    AppendJsonString(line, key);
    line += ':';
    AppendValue(line, value);
  }
  line += "}";
  return line;
}

std::string TextLine(std::string_view time, std::string_view component, std::string_view text) {
  std::string line(time);
  line += ' ';
  AppendEscapedText(line, component);
  line += ": ";
  AppendEscapedText(line, text);
  return line;
}

void Record(Level level, std::string_view component, std::string_view event, std::string_view text,
            const Fields& fields) {
  std::string line = CurrentFormat() == Format::kJson ? JsonLine(UtcStamp(), level, component, event, text, fields)
                                                      : TextLine(UtcStamp(), component, text);
  line += '\n';
  WriteAll(line);
}

void LogLine(std::string_view component, std::string_view text) { Record(Level::kInfo, component, "message", text); }

}  // namespace spingrasp::logging
