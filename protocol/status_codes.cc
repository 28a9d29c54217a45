// Solve status codes and names of the table protocol (status_codes.h).
#include "protocol/status_codes.h"

#include <stdexcept>

namespace spingrasp::protocol {

std::int32_t StatusCode(SolveStatus status) { return static_cast<std::int32_t>(status); }

std::optional<std::string> ApproachStatusName(std::int32_t code) {
  for (SolveStatus s : kAllSolveStatuses) {
    if (StatusCode(s) == code) return std::string(ToString(s));
  }
  return std::nullopt;
}

std::optional<std::string> StabilisationStatusName(std::int32_t code) {
  if (code == kNotPlannedCode) return std::string("not_planned");
  return ApproachStatusName(code);
}

std::int32_t StabilisationStatusCode(const std::string& name) {
  if (name == "not_planned") return kNotPlannedCode;
  for (SolveStatus s : kAllSolveStatuses) {
    if (name == ToString(s)) return StatusCode(s);
  }
  throw std::invalid_argument("stabilisation_status: unknown status '" + name + "'");
}

bool ConvergedCode(std::int32_t code) {
  for (SolveStatus s : kAllSolveStatuses) {
    if (StatusCode(s) == code) return Converged(s);
  }
  return false;
}

}  // namespace spingrasp::protocol
