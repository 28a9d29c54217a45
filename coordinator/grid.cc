// Grid file parsing and expansion (format in grid.h).
#include "coordinator/grid.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <yaml-cpp/yaml.h>

#include "runtime/strict_yaml.h"
#include "runtime/text_format.h"

namespace spingrasp::coordinator {
namespace {

constexpr char kFormat[] = "spingrasp-grid 1";
constexpr std::size_t kMaxPoints = 100000;

using runtime::General;
using runtime::YamlFieldError;
using runtime::YamlMap;
using runtime::YamlValue;

// A sequence of numbers or a range {from, to, step}; each value checked against |v| <= bound.
std::vector<double> Values(const YamlValue& v, double bound) {
  std::vector<double> out;
  if (v.IsSequence()) {
    const std::vector<YamlValue> items = v.Items();
    if (items.empty()) v.Fail("must not be empty");
    for (const YamlValue& item : items) out.push_back(item.Bounded(bound));
    return out;
  }
  if (!v.IsMap()) v.Fail("expected a list of numbers or {from, to, step}");
  const YamlMap range = v.Map({"from", "to", "step"});
  const double from = range.Required("from").Bounded(bound);
  const double to = range.Required("to").Bounded(bound);
  const YamlValue step_value = range.Required("step");
  const double step = step_value.Number();
  if (!(step > 0.0)) step_value.Fail("must be positive, got " + General(step));
  if (to < from) v.Fail("to (" + General(to) + ") is below from (" + General(from) + ")");
  // Values are from + i * step (not accumulated), so 0..315 step 45 gives exact multiples.
  const double count = std::floor((to - from) / step + 1e-9) + 1.0;
  if (count > static_cast<double>(kMaxPoints)) v.Fail("more than " + std::to_string(kMaxPoints) + " values");
  for (int i = 0; i < static_cast<int>(count); ++i) out.push_back(from + i * step);
  return out;
}

// Everything the reader checks; the caller adds the file's name to its errors.
Grid Read(const YAML::Node& doc, const std::string& default_name) {
  const YamlMap root(doc, "", {"format", "name", "cartesian", "phi3_deg", "spin_deg_s", "keys"});
  const YamlValue format = root.Required("format");
  if (!format.IsScalar() || format.Scalar() != kFormat) format.Fail(std::string("expected '") + kFormat + "'");
  Grid grid;
  grid.name = default_name;
  if (const auto name = root.Optional("name")) {
    grid.name = name->String();
    if (runtime::FirstControlCharacter(grid.name)) name->Fail("holds a control character: '" + runtime::Printable(grid.name) + "'");
  }
  if (const auto keys = root.Optional("keys")) {
    // Grid points one by one (e.g. the keys of requests the daemon could not plan).
    if (root.Has("cartesian") || root.Has("phi3_deg") || root.Has("spin_deg_s"))
      keys->Fail("give either keys or cartesian, phi3_deg and spin_deg_s, not both");
    const std::vector<YamlValue> items = keys->Items();
    if (items.empty()) keys->Fail("expected a non-empty list of [phi1_deg, phi2_deg, phi3_deg, spin_deg_s]");
    if (items.size() > kMaxPoints) keys->Fail("more than " + std::to_string(kMaxPoints) + " grid points");
    for (const YamlValue& k : items) {
      if (!k.IsSequence() || k.Items().size() != 4) k.Fail("expected [phi1_deg, phi2_deg, phi3_deg, spin_deg_s]");
      const std::vector<YamlValue> v = k.Items();
      grid.keys.push_back({v[0].Bounded(180.0), v[1].Bounded(180.0), v[2].Bounded(360.0), v[3].Bounded(90.0)});
    }
    return grid;
  }

  const YamlValue cartesian_value = root.Required("cartesian");
  if (!cartesian_value.IsMap())
    cartesian_value.Fail("expected {points: [[phi1, phi2], ...]} or {phi1_deg, phi2_deg}");
  const YamlMap cartesian = cartesian_value.Map({"points", "phi1_deg", "phi2_deg"});
  if (const auto points = cartesian.Optional("points")) {
    if (cartesian.Has("phi1_deg") || cartesian.Has("phi2_deg"))
      cartesian_value.Fail("give either points or phi1_deg and phi2_deg, not both");
    const std::vector<YamlValue> items = points->Items();
    if (items.empty()) points->Fail("expected a non-empty list of [phi1, phi2]");
    for (const YamlValue& p : items) {
      if (!p.IsSequence() || p.Items().size() != 2) p.Fail("expected [phi1_deg, phi2_deg]");
      const std::vector<YamlValue> angles = p.Items();
      grid.cartesian.push_back({angles[0].Bounded(180.0), angles[1].Bounded(180.0)});
    }
  } else {
    const std::vector<double> phi1 = Values(cartesian.Required("phi1_deg"), 180.0);
    const std::vector<double> phi2 = Values(cartesian.Required("phi2_deg"), 180.0);
    // Counted before the product is made: a file of a few bytes must not ask for gigabytes.
    if (static_cast<double>(phi1.size()) * static_cast<double>(phi2.size()) > static_cast<double>(kMaxPoints))
      cartesian_value.Fail("more than " + std::to_string(kMaxPoints) + " Cartesian points");
    for (double a : phi1) {
      for (double b : phi2) grid.cartesian.push_back({a, b});
    }
  }
  grid.phi3_deg = Values(root.Required("phi3_deg"), 360.0);
  grid.spin_deg_s = Values(root.Required("spin_deg_s"), 90.0);
  return grid;
}

Grid Parse(const std::string& text, const std::string& origin, const std::string& default_name) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw GridError(origin, e.mark.is_null() ? 0 : e.mark.line + 1, "(document)", "not valid YAML: " + e.msg);
  }
  if (!doc || doc.IsNull()) throw GridError(origin, 0, "(document)", "empty file");
  Grid grid;
  try {
    grid = Read(doc, default_name);
  } catch (const YamlFieldError& e) {
    throw GridError(origin, e.line(), e.field(), e.problem());
  }

  if (grid.size() > kMaxPoints) {
    throw GridError(origin, 0, "(grid)", "more than " + std::to_string(kMaxPoints) + " grid points");
  }
  // Angles a full turn apart (phi3 0 and 360) are one orientation: two tasks would search it twice.
  const auto turn = [](double deg) {
    const double w = std::fmod(deg, 360.0);
    return w < 0 ? w + 360.0 : w;
  };
  std::map<std::tuple<double, double, double, double>, storage::GridPoint> seen;
  for (const storage::GridPoint& p : grid.Points()) {
    const auto [it, fresh] = seen.emplace(std::tuple{turn(p.phi1_deg), turn(p.phi2_deg), turn(p.phi3_deg), p.spin_deg_s}, p);
    if (!fresh) {
      const auto text = [](const storage::GridPoint& g) {
        return "(" + General(g.phi1_deg) + ", " + General(g.phi2_deg) + ", " + General(g.phi3_deg) + ", " +
               General(g.spin_deg_s) + ")";
      };
      throw GridError(origin, 0, "(grid)",
                      "grid point " + text(p) +
                          (text(p) == text(it->second) ? " appears twice"
                                                       : " is the orientation of " + text(it->second) +
                                                             " (angles a full turn apart)"));
    }
  }
  return grid;
}

}  // namespace

GridError::GridError(const std::string& file, int line, const std::string& field, const std::string& problem)
    : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + field + ": " + problem),
      file_(file),
      line_(line),
      field_(field) {}

std::vector<storage::GridPoint> Grid::Points() const {
  std::vector<storage::GridPoint> points;
  points.reserve(size());
  std::int64_t id = 0;
  for (const auto& k : keys) points.push_back({id++, k[0], k[1], k[2], k[3]});
  for (const auto& c : cartesian) {
    for (double phi3 : phi3_deg) {
      for (double spin : spin_deg_s) points.push_back({id++, c[0], c[1], phi3, spin});
    }
  }
  return points;
}

nlohmann::json Grid::Spec() const {
  if (!keys.empty()) {
    nlohmann::json k = nlohmann::json::array();
    for (const auto& p : keys) k.push_back({p[0], p[1], p[2], p[3]});
    return {{"format", kFormat}, {"keys", k}};
  }
  nlohmann::json c = nlohmann::json::array();
  for (const auto& p : cartesian) c.push_back({p[0], p[1]});
  return {{"format", kFormat}, {"cartesian", c}, {"phi3_deg", phi3_deg}, {"spin_deg_s", spin_deg_s}};
}

Grid LoadGrid(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw GridError(path, 0, "(file)", "cannot be read");
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw GridError(path, 0, "(file)", "read error");
  return ParseGrid(text.str(), path, std::filesystem::path(path).stem().string());
}

Grid ParseGrid(const std::string& text, const std::string& origin, const std::string& default_name) {
  return Parse(text, origin, default_name);
}

}  // namespace spingrasp::coordinator
