// Numbers as text in log lines, messages and tool output, one home for every module, so that the
// same value reads the same in the coordinator's, the worker's and the daemon's lines.
#pragma once

#include <ios>
#include <sstream>
#include <string>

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

}  // namespace spingrasp::runtime
