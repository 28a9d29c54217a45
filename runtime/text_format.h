// Numbers as text in log lines, messages and tool output, one home for every module, so that the
// same value reads the same in the coordinator's, the worker's and the daemon's lines.
#pragma once

#include <cstdio>
#include <ios>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

namespace spingrasp::runtime {

/// `v` with `digits` digits after the point, as std::fixed prints it ("12.3" for 12.34 and 1).
inline std::string Fixed(double v, int digits) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(digits);
  os << v;
  return os.str();
}

/// `v` as a default std::ostream prints it (six significant digits, "1e+07"): for ranges and
/// values in error messages, where the user's own number should read as typed.
inline std::string General(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// "12.3 s": a duration with one decimal.
inline std::string SecondsText(double s) { return Fixed(s, 1) + " s"; }

/// `s` safe for a terminal and a line-based reader: control characters (newline, escape, DEL, ...)
/// as \n, \r, \t or \xNN. For text from outside (stored names, workers' errors, peers' ids): a
/// newline could forge an output line, an escape sequence rewrite the terminal.
inline std::string Printable(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7f) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\x%02x", static_cast<unsigned>(u));
      out += buffer;
    } else {
      out += c;
    }
  }
  return out;
}

/// Where `s` holds its first control character (as Printable escapes them), if anywhere.
inline std::optional<std::size_t> FirstControlCharacter(std::string_view s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char u = static_cast<unsigned char>(s[i]);
    if (u < 0x20 || u == 0x7f) return i;
  }
  return std::nullopt;
}

}  // namespace spingrasp::runtime
