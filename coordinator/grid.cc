// Grid file parsing and expansion (format in grid.h).
#include "coordinator/grid.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

#include <yaml-cpp/yaml.h>

namespace spingrasp::coordinator {
namespace {

constexpr char kFormat[] = "spingrasp-grid 1";
constexpr std::size_t kMaxPoints = 100000;

std::string Str(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

int LineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

class Parser {
 public:
  explicit Parser(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& field, const std::string& problem) const {
    throw GridError(origin_, node ? LineOf(node) : 0, field, problem);
  }

  void CheckKeys(const YAML::Node& map, const std::string& field, const std::set<std::string>& allowed) const {
    for (const auto& item : map) {
      const std::string key = item.first.Scalar();
      if (allowed.count(key) == 0) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail(item.first, field.empty() ? key : field + "." + key, "unknown key (expected one of: " + list + ")");
      }
    }
  }

  YAML::Node Required(const YAML::Node& map, const std::string& key, const std::string& field) const {
    const YAML::Node node = map[key];
    if (!node) Fail(map, field, "missing");
    return node;
  }

  double Number(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) Fail(node, field, "expected a number");
    double v = 0.0;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      Fail(node, field, "expected a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(v)) Fail(node, field, "must be finite, got " + node.Scalar());
    return v;
  }

  // A sequence of numbers or a range {from, to, step}; each value checked against |v| <= bound.
  std::vector<double> Values(const YAML::Node& node, const std::string& field, double bound) const {
    std::vector<double> out;
    if (node.IsSequence()) {
      if (node.size() == 0) Fail(node, field, "must not be empty");
      for (std::size_t i = 0; i < node.size(); ++i) {
        out.push_back(Bounded(node[i], field + "[" + std::to_string(i) + "]", bound));
      }
      return out;
    }
    if (!node.IsMap()) Fail(node, field, "expected a list of numbers or {from, to, step}");
    CheckKeys(node, field, {"from", "to", "step"});
    const double from = Bounded(Required(node, "from", field + ".from"), field + ".from", bound);
    const double to = Bounded(Required(node, "to", field + ".to"), field + ".to", bound);
    const YAML::Node step_node = Required(node, "step", field + ".step");
    const double step = Number(step_node, field + ".step");
    if (!(step > 0.0)) Fail(step_node, field + ".step", "must be positive, got " + Str(step));
    if (to < from) Fail(node, field, "to (" + Str(to) + ") is below from (" + Str(from) + ")");
    // Values are from + i * step (not accumulated), so 0..315 step 45 gives exact multiples.
    const double count = std::floor((to - from) / step + 1e-9) + 1.0;
    if (count > static_cast<double>(kMaxPoints)) Fail(node, field, "more than " + std::to_string(kMaxPoints) + " values");
    for (int i = 0; i < static_cast<int>(count); ++i) out.push_back(from + i * step);
    return out;
  }

  double Bounded(const YAML::Node& node, const std::string& field, double bound) const {
    const double v = Number(node, field);
    if (std::abs(v) > bound) Fail(node, field, "must be in [" + Str(-bound) + ", " + Str(bound) + "], got " + Str(v));
    return v;
  }

  Grid Parse(const std::string& text, const std::string& default_name) const {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
      throw GridError(origin_, e.mark.is_null() ? 0 : e.mark.line + 1, "(document)", "not valid YAML: " + e.msg);
    }
    if (!root || root.IsNull()) throw GridError(origin_, 0, "(document)", "empty file");
    if (!root.IsMap()) Fail(root, "(document)", "expected a map with keys format, cartesian, phi3_deg, spin_deg_s");
    CheckKeys(root, "", {"format", "name", "cartesian", "phi3_deg", "spin_deg_s"});

    const YAML::Node format = Required(root, "format", "format");
    if (!format.IsScalar() || format.Scalar() != kFormat) {
      Fail(format, "format", std::string("expected '") + kFormat + "'");
    }
    Grid grid;
    grid.name = default_name;
    if (const YAML::Node name = root["name"]) {
      if (!name.IsScalar() || name.Scalar().empty()) Fail(name, "name", "expected a non-empty string");
      grid.name = name.Scalar();
    }

    const YAML::Node cartesian = Required(root, "cartesian", "cartesian");
    if (!cartesian.IsMap()) Fail(cartesian, "cartesian", "expected {points: [[phi1, phi2], ...]} or {phi1_deg, phi2_deg}");
    if (const YAML::Node points = cartesian["points"]) {
      CheckKeys(cartesian, "cartesian", {"points"});
      if (!points.IsSequence() || points.size() == 0) Fail(points, "cartesian.points", "expected a non-empty list of [phi1, phi2]");
      for (std::size_t i = 0; i < points.size(); ++i) {
        const std::string field = "cartesian.points[" + std::to_string(i) + "]";
        const YAML::Node p = points[i];
        if (!p.IsSequence() || p.size() != 2) Fail(p, field, "expected [phi1_deg, phi2_deg]");
        grid.cartesian.push_back({Bounded(p[0], field + "[0]", 180.0), Bounded(p[1], field + "[1]", 180.0)});
      }
    } else {
      CheckKeys(cartesian, "cartesian", {"phi1_deg", "phi2_deg"});
      const std::vector<double> phi1 = Values(Required(cartesian, "phi1_deg", "cartesian.phi1_deg"), "cartesian.phi1_deg", 180.0);
      const std::vector<double> phi2 = Values(Required(cartesian, "phi2_deg", "cartesian.phi2_deg"), "cartesian.phi2_deg", 180.0);
      for (double a : phi1) {
        for (double b : phi2) grid.cartesian.push_back({a, b});
      }
    }
    grid.phi3_deg = Values(Required(root, "phi3_deg", "phi3_deg"), "phi3_deg", 360.0);
    grid.spin_deg_s = Values(Required(root, "spin_deg_s", "spin_deg_s"), "spin_deg_s", 90.0);

    if (grid.cartesian.size() * grid.phi3_deg.size() * grid.spin_deg_s.size() > kMaxPoints) {
      throw GridError(origin_, 0, "(grid)", "more than " + std::to_string(kMaxPoints) + " grid points");
    }
    std::set<std::tuple<double, double, double, double>> seen;
    for (const storage::GridPoint& p : grid.Points()) {
      if (!seen.emplace(p.phi1_deg, p.phi2_deg, p.phi3_deg, p.spin_deg_s).second) {
        throw GridError(origin_, 0, "(grid)",
                        "grid point (" + Str(p.phi1_deg) + ", " + Str(p.phi2_deg) + ", " + Str(p.phi3_deg) + ", " +
                            Str(p.spin_deg_s) + ") appears twice");
      }
    }
    return grid;
  }

 private:
  std::string origin_;
};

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
  for (const auto& c : cartesian) {
    for (double phi3 : phi3_deg) {
      for (double spin : spin_deg_s) points.push_back({id++, c[0], c[1], phi3, spin});
    }
  }
  return points;
}

nlohmann::json Grid::Spec() const {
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
  return Parser(origin).Parse(text, default_name);
}

}  // namespace spingrasp::coordinator
