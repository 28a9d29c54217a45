// NumericalFailure: the one exception of the planner for dynamics that cannot be integrated, as
// opposed to a caller's or a programmer's mistake. The NLPs (planner/problem) catch exactly this type in
// Evaluate and report a failed evaluation, on which Ipopt backtracks; every other exception there is
// a bug and propagates.
#pragma once

#include <stdexcept>
#include <string>

namespace spingrasp {

/// The integrator could not follow the motion: its step limit was reached, or no step size met the
/// tolerance (dynamics too stiff or not finite). It is a std::invalid_argument because outside an NLP
/// such dynamics come from the caller's model or trajectory: `spingrasp simulate` and the daemon
/// report them as bad input, as they did before this type existed.
class NumericalFailure : public std::invalid_argument {
 public:
  explicit NumericalFailure(const std::string& what) : std::invalid_argument(what) {}
};

}  // namespace spingrasp
