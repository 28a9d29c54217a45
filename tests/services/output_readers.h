// Readers of the executables' output files for the end-to-end tests of the user paths, written apart
// from the code that writes them (no planner, protocol or pictures code): a CSV reader (comments,
// header, quoted fields), the trajectory file's checks against docs/trajectory-format.md, and the few
// facts of the reference scenario those checks need, read from its YAML and URDF text.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace spingrasp::services::testing {

struct CsvFile {
  std::vector<std::string> comments;  // '#' lines, without the '#' and one following space
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error("no column '" + name + "'");
    return static_cast<int>(it - header.begin());
  }
  // The column as numbers; throws naming the row of a field that is not a finite number.
  std::vector<double> Numbers(const std::string& name) const {
    const int c = Column(name);
    std::vector<double> out;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const std::string& field = rows[r].at(static_cast<std::size_t>(c));
      char* end = nullptr;
      const double v = std::strtod(field.c_str(), &end);
      if (field.empty() || *end != '\0' || !std::isfinite(v)) {
        throw std::runtime_error("row " + std::to_string(r + 1) + " column " + name + ": '" + field + "' is not a number");
      }
      out.push_back(v);
    }
    return out;
  }
};

// One line into fields: commas separate, a field in double quotes may hold commas and "" for a quote.
inline std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"' && fields.back().empty()) {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  if (quoted) throw std::runtime_error("unterminated quoted field in: " + line);
  return fields;
}

// Comment lines may come before the header only; every row has the header's number of fields.
inline CsvFile ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  CsvFile csv;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (csv.header.empty() && !line.empty() && line[0] == '#') {
      csv.comments.push_back(line.size() > 1 && line[1] == ' ' ? line.substr(2) : line.substr(1));
      continue;
    }
    if (line.empty()) throw std::runtime_error(path + ":" + std::to_string(number) + ": empty line");
    std::vector<std::string> fields = SplitCsvLine(line);
    if (csv.header.empty()) {
      csv.header = fields;
      continue;
    }
    if (fields.size() != csv.header.size()) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": " + std::to_string(fields.size()) +
                               " fields, the header has " + std::to_string(csv.header.size()));
    }
    csv.rows.push_back(std::move(fields));
  }
  if (csv.header.empty()) throw std::runtime_error(path + ": no header");
  return csv;
}

// The reference scenario's facts the checks use, read from its text: phase durations, d_pre, the
// joint-acceleration tolerance, and the URDF's revolute joints' limits in chain order.
struct ScenarioFacts {
  double approach_s = 0, tracking_s = 0, stabilisation_s = 0, d_pre = 0, joint_acceleration_limit = 0;
  double pose_position = 0, pose_orientation_deg = 0;  // the grasp's tolerances [m], [deg]
  std::vector<double> lower, upper, effort, velocity;  // per joint
};

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `key: number` inside the YAML block `block:` (two-space indented keys, as the reference file has).
inline double YamlNumber(const std::string& yaml, const std::string& block, const std::string& key) {
  const std::size_t at = yaml.find("\n" + block + ":");
  if (at == std::string::npos) throw std::runtime_error("no block '" + block + "'");
  const std::regex entry("\n  " + key + ":[ ]*([-+0-9.eE]+)");
  std::smatch m;
  const std::string rest = yaml.substr(at + 1);
  const std::size_t end = rest.find("\n\n");
  const std::string body = rest.substr(0, end);
  if (!std::regex_search(body, m, entry)) throw std::runtime_error("no '" + block + "." + key + "'");
  return std::stod(m[1]);
}

inline ScenarioFacts ReadReferenceFacts(const std::string& scenario_dir) {
  const std::string yaml = ReadText(scenario_dir + "/scenario.yaml");
  ScenarioFacts f;
  f.approach_s = YamlNumber(yaml, "phases", "approach");
  f.tracking_s = YamlNumber(yaml, "phases", "tracking");
  f.stabilisation_s = YamlNumber(yaml, "phases", "stabilisation");
  f.d_pre = YamlNumber(yaml, "gripper", "d_pre");
  f.joint_acceleration_limit = YamlNumber(yaml, "tolerances", "joint_acceleration_limit");
  f.pose_position = YamlNumber(yaml, "tolerances", "pose_position");
  f.pose_orientation_deg = YamlNumber(yaml, "tolerances", "pose_orientation_deg");
  const std::string urdf = ReadText(scenario_dir + "/servicer.urdf");
  const std::regex joint("<joint[^>]*type=\"revolute\"[\\s\\S]*?<limit lower=\"([^\"]+)\" upper=\"([^\"]+)\" "
                         "effort=\"([^\"]+)\" velocity=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(urdf.begin(), urdf.end(), joint); it != std::sregex_iterator(); ++it) {
    f.lower.push_back(std::stod((*it)[1]));
    f.upper.push_back(std::stod((*it)[2]));
    f.effort.push_back(std::stod((*it)[3]));
    f.velocity.push_back(std::stod((*it)[4]));
  }
  return f;
}

// docs/trajectory-format.md's columns, in order.
inline std::vector<std::string> TrajectoryColumns() {
  std::vector<std::string> c = {"t", "phase", "base_px", "base_py", "base_pz", "base_qw", "base_qx", "base_qy", "base_qz"};
  for (const char* stem : {"theta", "theta_dot", "tau"}) {
    for (int j = 1; j <= 7; ++j) c.push_back(stem + std::to_string(j));
  }
  for (const char* frame : {"ee", "grasp"}) {
    for (const char* s : {"_px", "_py", "_pz", "_qw", "_qx", "_qy", "_qz"}) c.push_back(frame + std::string(s));
  }
  c.push_back("least_distance");
  c.push_back("least_pair");
  return c;
}

// A trajectory file's quantities, with the format's checks: every problem found, one line each (empty:
// the file is what docs/trajectory-format.md says, and the manoeuvre meets the grasp conditions it
// states, for a feasible plan).
struct TrajectoryCheck {
  std::vector<std::string> problems;
  std::size_t rows = 0;
  double spacing = 0, duration = 0;
  std::vector<int> phase_rows{0, 0, 0};
};

inline TrajectoryCheck CheckTrajectoryFile(const std::string& path, const ScenarioFacts& facts, double rate_hz) {
  TrajectoryCheck out;
  auto problem = [&](const std::string& p) { out.problems.push_back(p); };
  CsvFile csv;
  try {
    csv = ReadCsv(path);
  } catch (const std::exception& e) {
    problem(e.what());
    return out;
  }
  out.rows = csv.rows.size();
  const auto has_comment = [&](const std::string& text) {
    return std::any_of(csv.comments.begin(), csv.comments.end(),
                       [&](const std::string& c) { return c.find(text) != std::string::npos; });
  };
  if (!has_comment("spingrasp trajectory v1")) problem("no '# spingrasp trajectory v1' comment");
  if (!has_comment("reference")) problem("no comment names the scenario");
  if (csv.header != TrajectoryColumns()) {
    std::string got;
    for (const std::string& h : csv.header) got += h + ",";
    problem("header is not the documented one: " + got);
    return out;
  }
  if (csv.rows.size() < 3) {
    problem("fewer than 3 rows");
    return out;
  }
  std::map<std::string, std::vector<double>> v;
  try {
    for (const std::string& c : TrajectoryColumns()) {
      if (c != "least_pair") v[c] = csv.Numbers(c);
    }
  } catch (const std::exception& e) {
    problem(e.what());
    return out;
  }
  const std::vector<double>& t = v["t"];
  const std::size_t n = t.size();
  out.spacing = 1.0 / rate_hz;
  out.duration = t.back() - t.front();
  if (std::abs(t.front()) > 1e-12) problem("t starts at " + std::to_string(t.front()) + ", not 0");
  for (std::size_t i = 1; i < n; ++i) {
    if (!(t[i] > t[i - 1])) {
      problem("t does not increase at row " + std::to_string(i + 1));
      break;
    }
    // The sample spacing, except a shorter last step at a phase's end.
    if (std::abs(t[i] - t[i - 1] - out.spacing) > 1e-9 && !(t[i] - t[i - 1] < out.spacing)) {
      problem("t steps by " + std::to_string(t[i] - t[i - 1]) + " s at row " + std::to_string(i + 1));
      break;
    }
  }
  // Phases 1, 2, 3 in that order, never back.
  const std::vector<double>& phase = v["phase"];
  for (std::size_t i = 0; i < n; ++i) {
    const double p = phase[i];
    if (p != 1.0 && p != 2.0 && p != 3.0) {
      problem("phase " + std::to_string(p) + " at row " + std::to_string(i + 1));
      break;
    }
    ++out.phase_rows[static_cast<int>(p) - 1];
    if (i > 0 && p < phase[i - 1]) problem("phase goes back at row " + std::to_string(i + 1));
  }
  if (phase.front() != 1.0) problem("the first row is not in phase 1");
  for (std::size_t i = 0; i < n; ++i) {
    const auto norm = [&](const std::string& stem) {
      return std::sqrt(std::pow(v[stem + "qw"][i], 2) + std::pow(v[stem + "qx"][i], 2) + std::pow(v[stem + "qy"][i], 2) +
                       std::pow(v[stem + "qz"][i], 2));
    };
    for (const char* stem : {"base_", "ee_", "grasp_"}) {
      if (std::abs(norm(stem) - 1.0) > 1e-6) {
        problem(std::string(stem) + "q is not a unit quaternion at row " + std::to_string(i + 1));
        i = n;
        break;
      }
    }
  }
  if (facts.lower.size() != 7) {
    problem("the URDF has " + std::to_string(facts.lower.size()) + " revolute joints, not 7");
    return out;
  }
  for (int j = 0; j < 7; ++j) {
    const std::string k = std::to_string(j + 1);
    const auto& theta = v["theta" + k];
    const auto& rate = v["theta_dot" + k];
    const auto& tau = v["tau" + k];
    for (std::size_t i = 0; i < n; ++i) {
      if (theta[i] < facts.lower[j] || theta[i] > facts.upper[j]) {
        problem("theta" + k + " = " + std::to_string(theta[i]) + " rad outside the URDF range at row " + std::to_string(i + 1));
        break;
      }
      if (std::abs(rate[i]) > facts.velocity[j]) {
        problem("theta_dot" + k + " = " + std::to_string(rate[i]) + " rad/s above the URDF velocity at row " +
                std::to_string(i + 1));
        break;
      }
      if (std::abs(tau[i]) > facts.effort[j]) {
        problem("tau" + k + " = " + std::to_string(tau[i]) + " N m above the URDF effort at row " + std::to_string(i + 1));
        break;
      }
      if (i > 0 && std::abs(rate[i] - rate[i - 1]) > facts.joint_acceleration_limit * (t[i] - t[i - 1]) + 1e-9) {
        problem("theta_dot" + k + " steps by " + std::to_string(rate[i] - rate[i - 1]) + " rad/s at row " +
                std::to_string(i + 1));
        break;
      }
    }
  }
  // Positions in metres near the Servicer: the Target's centre of mass is a few metres out on +x.
  for (const char* stem : {"base_p", "ee_p", "grasp_p"}) {
    for (const char* axis : {"x", "y", "z"}) {
      for (double x : v[std::string(stem) + axis]) {
        if (std::abs(x) > 10.0) {
          problem(std::string(stem) + axis + " = " + std::to_string(x) + " m: not metres near the Servicer");
          break;
        }
      }
    }
  }
  const std::regex pair("[A-Za-z0-9_]+-[A-Za-z0-9_]+");
  const int pair_column = csv.Column("least_pair");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::regex_match(csv.rows[i][static_cast<std::size_t>(pair_column)], pair)) {
      problem("least_pair '" + csv.rows[i][static_cast<std::size_t>(pair_column)] + "' at row " + std::to_string(i + 1) +
              " is not bodyA-bodyB");
      break;
    }
    if (v["least_distance"][i] < -1e-9) {
      problem("least_distance " + std::to_string(v["least_distance"][i]) + " m (penetration) at row " +
              std::to_string(i + 1));
      break;
    }
  }
  // The grasp conditions of the format's last paragraph, at the rows of t_f1 and t_f1 + t_f2.
  const auto row_at = [&](double time) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (std::abs(t[i] - time) < std::abs(t[best] - time)) best = i;
    }
    return best;
  };
  const auto z_axis = [&](const std::string& stem, std::size_t i) {
    const double w = v[stem + "qw"][i], x = v[stem + "qx"][i], y = v[stem + "qy"][i], z = v[stem + "qz"][i];
    return std::vector<double>{2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)};
  };
  const std::size_t pre = row_at(facts.approach_s), grasp = row_at(facts.approach_s + facts.tracking_s);
  if (std::abs(t[pre] - facts.approach_s) > 1e-6) problem("no row at t_f1 = " + std::to_string(facts.approach_s) + " s");
  if (std::abs(t[grasp] - facts.approach_s - facts.tracking_s) > 1e-6) problem("no row at the grasp time");
  double pre_gap = 0, grasp_gap = 0;
  const std::vector<double> z_e = z_axis("ee_", pre);
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const std::string ee = std::string("ee_p") + axes[a], g = std::string("grasp_p") + axes[a];
    pre_gap += std::pow(v[ee][pre] + facts.d_pre * z_e[static_cast<std::size_t>(a)] - v[g][pre], 2);
    grasp_gap += std::pow(v[ee][grasp] - v[g][grasp], 2);
  }
  if (std::sqrt(pre_gap) > 1e-3) problem("pre-grasp condition missed by " + std::to_string(std::sqrt(pre_gap)) + " m");
  if (std::sqrt(grasp_gap) > 1e-3) problem("grasp condition missed by " + std::to_string(std::sqrt(grasp_gap)) + " m");
  if (phase[pre] != 1.0 && phase[pre] != 2.0) problem("t_f1 is not at the approach's end");
  if (phase[grasp] != 2.0) problem("the grasp time is not in the tracking phase");
  return out;
}

}  // namespace spingrasp::services::testing
