// Number formatting shared by the coordinator's log lines (service.cc) and spingrasp-status's text
// output (status_main.cc). Header-only: spingrasp-status does not link spingrasp::coordinator.
#pragma once

#include <ios>
#include <sstream>
#include <string>

namespace spingrasp::coordinator {

// `v` with `digits` digits after the point, as std::fixed prints it ("12.3" for 12.34 and 1).
inline std::string Fixed(double v, int digits) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(digits);
  os << v;
  return os.str();
}

}  // namespace spingrasp::coordinator
