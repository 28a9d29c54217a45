// StallRule (solver.h): its checks and its text form on command lines; the rule itself runs in the
// Ipopt adapter's per-iteration callback.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "planner/solver/solver.h"

namespace spingrasp {

bool StallRule::IsValid(std::string* why) const {
  std::ostringstream e;
  if (iterations < 0) e << "stall.iterations must be >= 0 (0 = off), got " << iterations;
  else if (!(reduction > 0 && reduction <= 1)) e << "stall.reduction must be in (0, 1], got " << reduction;
  else if (!(infeasibility >= 0 && std::isfinite(infeasibility)))
    e << "stall.infeasibility must be >= 0 and finite, got " << infeasibility;
  if (why) *why = e.str();
  return e.str().empty();
}

StallRule StallRuleFromText(const std::string& text) {
  StallRule rule;
  if (text == "off") return rule;
  std::istringstream in(text);
  std::string w, r, t, rest;
  if (!std::getline(in, w, ',') || !std::getline(in, r, ',') || !std::getline(in, t, ',') || std::getline(in, rest))
    throw std::invalid_argument("stall rule '" + text + "': expected off or W,REDUCTION,INFEASIBILITY (e.g. 30,0.9,0.1)");
  try {
    size_t used = 0;
    rule.iterations = std::stoi(w, &used);
    if (used != w.size()) throw std::invalid_argument(w);
    rule.reduction = std::stod(r, &used);
    if (used != r.size()) throw std::invalid_argument(r);
    rule.infeasibility = std::stod(t, &used);
    if (used != t.size()) throw std::invalid_argument(t);
  } catch (const std::logic_error&) {
    throw std::invalid_argument("stall rule '" + text + "': W must be an integer, REDUCTION and INFEASIBILITY numbers");
  }
  std::string why;
  if (rule.iterations < 1) throw std::invalid_argument("stall rule '" + text + "': W must be >= 1 (or the rule off)");
  if (!rule.IsValid(&why)) throw std::invalid_argument("stall rule '" + text + "': " + why);
  return rule;
}

std::string StallRuleText(const StallRule& rule) {
  if (!rule.enabled()) return "off";
  std::ostringstream o;  // 6 significant digits: for messages and --help, not a lossless form
  o << rule.iterations << "," << rule.reduction << "," << rule.infeasibility;
  return o.str();
}

}  // namespace spingrasp
