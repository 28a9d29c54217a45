// The 4-D look-up key, its metric and nearest-entry search (see lookup_key.h for the metric's weights).
#include "planner/lookup/lookup_key.h"

#include "planner/dynamics/angles.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace spingrasp {

namespace {

bool Finite(const LookupKey& k) {
  return std::isfinite(k.phi1_deg) && std::isfinite(k.phi2_deg) && std::isfinite(k.phi3_deg) &&
         std::isfinite(k.spin_deg_s);
}
}  // namespace

LookupKey LookupKey::FromTask(const GraspTask& task) {
  return LookupKey{task.phi(0) * kRadToDeg, task.phi(1) * kRadToDeg, task.phi(2) * kRadToDeg,
                   task.spin_rate * kRadToDeg};
}

std::string LookupKey::ToString() const {
  std::ostringstream o;
  o << "(" << phi1_deg << ", " << phi2_deg << ", " << phi3_deg << ", " << spin_deg_s << ")";
  return o.str();
}

bool LookupMetric::IsValid(std::string* why) const {
  std::ostringstream e;
  if (!(std::isfinite(angle_weight) && angle_weight >= 0)) {
    e << "angle_weight must be finite and >= 0, got " << angle_weight;
  } else if (!(std::isfinite(spin_weight) && spin_weight >= 0)) {
    e << "spin_weight must be finite and >= 0, got " << spin_weight;
  } else if (angle_weight == 0 && spin_weight == 0) {
    e << "angle_weight and spin_weight are both 0";
  }
  if (why) *why = e.str();
  return e.str().empty();
}

double WrapDegrees(double angle_deg) {
  double w = std::fmod(angle_deg, 360.0);  // (-360, 360)
  if (w > 180.0) w -= 360.0;
  if (w <= -180.0) w += 360.0;
  return w;
}

double KeyDistance(const LookupKey& a, const LookupKey& b, const LookupMetric& metric) {
  const double d1 = a.phi1_deg - b.phi1_deg;
  const double d2 = a.phi2_deg - b.phi2_deg;
  const double d3 = WrapDegrees(a.phi3_deg - b.phi3_deg);
  const double ds = a.spin_deg_s - b.spin_deg_s;
  const double wa = metric.angle_weight, ws = metric.spin_weight;
  return std::sqrt(wa * wa * (d1 * d1 + d2 * d2 + d3 * d3) + ws * ws * ds * ds);
}

std::vector<Neighbour> NearestEntries(const std::vector<TableEntry>& entries, const LookupKey& query, int k,
                                      const LookupMetric& metric) {
  if (k < 1) throw std::invalid_argument("NearestEntries: k must be >= 1, got " + std::to_string(k));
  std::string why;
  if (!metric.IsValid(&why)) throw std::invalid_argument("NearestEntries: metric: " + why);
  if (!Finite(query)) throw std::invalid_argument("NearestEntries: query key " + query.ToString() + " is not finite");
  std::vector<Neighbour> all;
  all.reserve(entries.size());
  for (int i = 0; i < static_cast<int>(entries.size()); ++i) {
    all.push_back(Neighbour{i, KeyDistance(entries[i].key, query, metric)});
  }
  const auto closer = [](const Neighbour& a, const Neighbour& b) {
    return a.distance < b.distance || (a.distance == b.distance && a.index < b.index);
  };
  const size_t n = std::min(all.size(), static_cast<size_t>(k));
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(n), all.end(), closer);
  all.resize(n);
  return all;
}

Neighbour NearestEntry(const std::vector<TableEntry>& entries, const LookupKey& query, const LookupMetric& metric) {
  const std::vector<Neighbour> n = NearestEntries(entries, query, 1, metric);
  return n.empty() ? Neighbour{} : n.front();
}

}  // namespace spingrasp
