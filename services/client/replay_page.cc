// The 3D replay page of a trajectory file (replay_page.h).
#include "services/client/replay_page.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "planner/collision/collision_world.h"
#include "planner/dynamics/algorithms.h"
#include "planner/validation/trajectory_file.h"
#include "services/client/replay_assets.h"
#include "services/client/svg_plot.h"  // XmlEscape
#include "services/common/csv_table.h"
#include "services/common/output_file.h"

namespace spingrasp::services {

namespace {

// The file is written with 12 significant digits; its tool frame is the planner's forward kinematics.
constexpr double kToolFrameTolerance = 1e-6;  // [m], [rad]
constexpr double kUnitQuaternionTolerance = 1e-6;

double AngleBetween(const Matrix3d& a, const Matrix3d& b) { return Eigen::AngleAxisd(a.transpose() * b).angle(); }

// Numbers of the page's data, rounded to 9 significant digits (nanometres at these sizes): the page
// is a third of the size it would be with every digit.
double Rounded(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return std::strtod(buf, nullptr);
}

void AppendPose(nlohmann::json& out, const Posed& X) {
  const Eigen::Vector4d q = RotationToQuat(X.R);
  for (int i = 0; i < 3; ++i) out.push_back(Rounded(X.p(i)));
  for (int i = 0; i < 4; ++i) out.push_back(Rounded(q(i)));
}

nlohmann::json PoseJson(const Posed& X) {
  nlohmann::json out = nlohmann::json::array();
  AppendPose(out, X);
  return out;
}

// The collision bodies of a "bodyA-bodyB" pair name (body names may hold '-' only where a split
// leaves two known names).
std::pair<int, int> PairBodies(const Scenario& scenario, const std::string& pair) {
  for (std::size_t dash = pair.find('-'); dash != std::string::npos; dash = pair.find('-', dash + 1)) {
    try {
      return {scenario.CollisionBodyIndex(pair.substr(0, dash)), scenario.CollisionBodyIndex(pair.substr(dash + 1))};
    } catch (const std::invalid_argument&) {
    }
  }
  throw std::invalid_argument("'" + pair + "' is not two collision bodies of scenario '" + scenario.name + "'");
}

// "<name> (<hash>)" from the "# scenario:" comment.
void CheckScenarioComment(const std::vector<std::string>& comments, const std::string& name, const Scenario& scenario) {
  for (const std::string& c : comments) {
    if (c.rfind("scenario: ", 0) != 0) continue;
    const std::size_t open = c.find('('), close = c.rfind(')');
    const std::string hash = open != std::string::npos && close > open ? c.substr(open + 1, close - open - 1) : "";
    if (hash != scenario.content_hash) {
      throw std::invalid_argument(name + ": written for scenario '" + c.substr(10) + "', not for '" +
                                  scenario.name + "' (" + scenario.content_hash + ", " + scenario.source_path +
                                  "): give its scenario with --scenario");
    }
    return;
  }
  throw std::invalid_argument(name + ": no '# scenario: NAME (HASH)' comment: not a trajectory file");
}

Posed PoseOf(const std::vector<std::string>& f, const std::vector<int>& c, const std::string& what,
             const std::string& name, int line_no) {
  const Vector3d p(ParseNumber(f[c[0]], what + "_px", name, line_no), ParseNumber(f[c[1]], what + "_py", name, line_no),
                   ParseNumber(f[c[2]], what + "_pz", name, line_no));
  Eigen::Vector4d q;
  const char* parts[] = {"_qw", "_qx", "_qy", "_qz"};
  for (int i = 0; i < 4; ++i) q(i) = ParseNumber(f[c[3 + i]], what + parts[i], name, line_no);
  if (std::abs(q.norm() - 1.0) > kUnitQuaternionTolerance) {
    throw std::invalid_argument(Where(name, line_no) + what + " quaternion has norm " + std::to_string(q.norm()) +
                                ", not 1");
  }
  return Posed(QuatToRotation<double>(q / q.norm()), p);
}

std::vector<int> PoseColumns(const CsvTable& table, const std::string& what, const std::string& name) {
  std::vector<int> out;
  for (const char* part : {"_px", "_py", "_pz", "_qw", "_qx", "_qy", "_qz"}) out.push_back(Column(table, what + part, name));
  return out;
}

// The page's template with its markers replaced, each once, left to right (the inserted texts are
// not searched again).
std::string Fill(const std::string& page, const std::vector<std::pair<std::string, std::string>>& parts) {
  std::string out;
  std::size_t from = 0;
  for (const auto& [marker, text] : parts) {
    const std::size_t at = page.find(marker, from);
    if (at == std::string::npos) throw std::logic_error("replay page template lacks " + marker);
    out.append(page, from, at - from).append(text);
    from = at + marker.size();
  }
  return out.append(page, from, std::string::npos);
}

// Text inside a <script> element must not close it.
std::string ScriptSafe(std::string text) {
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3)) text.insert(at + 1, "\\");
  return text;
}

}  // namespace

ReplayTrajectory ParseReplayTrajectory(std::istream& in, const std::string& name, const Scenario& scenario) {
  const CsvTable table = ReadCsvTable(in, name);
  ReplayTrajectory out;
  out.source = name;
  for (const std::string& c : table.comments) out.comments.push_back(c.rfind(' ', 0) == 0 ? c.substr(1) : c);
  CheckScenarioComment(out.comments, name, scenario);
  if (table.rows.empty()) throw std::invalid_argument(name + ": no samples");
  const int n = scenario.robot.num_joints();
  const int c_t = Column(table, "t", name), c_phase = Column(table, "phase", name);
  const int c_distance = Column(table, "least_distance", name), c_pair = Column(table, "least_pair", name);
  const std::vector<int> c_base = PoseColumns(table, "base", name), c_ee = PoseColumns(table, "ee", name),
                         c_grasp = PoseColumns(table, "grasp", name);
  std::vector<int> c_q;
  for (int j = 1; j <= n; ++j) c_q.push_back(Column(table, "theta" + std::to_string(j), name));
  MultibodyData<double> data(scenario.robot);
  for (const auto& [line_no, f] : table.rows) {
    ReplaySample s;
    s.t = ParseNumber(f[c_t], "t", name, line_no);
    if (!out.samples.empty() && !(s.t > out.samples.back().t)) {
      throw std::invalid_argument(Where(name, line_no) + "time " + f[c_t] + " does not increase (previous " +
                                  std::to_string(out.samples.back().t) + ")");
    }
    const double phase = ParseNumber(f[c_phase], "phase", name, line_no);
    if (phase != 1 && phase != 2 && phase != 3) {
      throw std::invalid_argument(Where(name, line_no) + "phase is '" + f[c_phase] + "', not 1, 2 or 3");
    }
    s.phase = static_cast<int>(phase);
    if (!out.samples.empty() && s.phase < out.samples.back().phase) {
      throw std::invalid_argument(Where(name, line_no) + "phase goes back from " +
                                  std::to_string(out.samples.back().phase) + " to " + f[c_phase]);
    }
    s.X_OB = PoseOf(f, c_base, "base", name, line_no);
    s.X_OE = PoseOf(f, c_ee, "ee", name, line_no);
    s.X_OG = PoseOf(f, c_grasp, "grasp", name, line_no);
    s.q.resize(n);
    for (int j = 0; j < n; ++j) s.q(j) = ParseNumber(f[c_q[j]], table.header[c_q[j]], name, line_no);
    s.least_distance = ParseNumber(f[c_distance], "least_distance", name, line_no);
    s.least_pair = f[c_pair];
    if (!s.least_pair.empty()) {
      try {
        PairBodies(scenario, s.least_pair);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(Where(name, line_no) + "column least_pair: " + e.what());
      }
    }
    ForwardKinematics<double>(scenario.robot, data, s.X_OB, s.q);
    const Posed X_OE = FramePose(scenario.robot, data, scenario.gripper.tool_frame);
    const double dp = (X_OE.p - s.X_OE.p).norm(), dr = AngleBetween(X_OE.R, s.X_OE.R);
    if (dp > kToolFrameTolerance || dr > kToolFrameTolerance) {
      throw std::invalid_argument(Where(name, line_no) + "the tool frame (ee_*) is " + std::to_string(dp) + " m and " +
                                  std::to_string(dr) + " rad from the forward kinematics of the row's base pose and " +
                                  "joint angles in scenario '" + scenario.name + "'");
    }
    out.samples.push_back(std::move(s));
  }
  return out;
}

ReplayTrajectory ReadReplayTrajectory(const std::string& path, const Scenario& scenario) {
  std::ifstream f(path);
  if (!f) throw std::invalid_argument("cannot read '" + path + "'");
  return ParseReplayTrajectory(f, path, scenario);
}

ReplayTrajectory ReplayOfManeuver(const Scenario& scenario, const ManeuverTrajectory& trajectory,
                                  const std::string& comment, const std::string& source, std::string* csv_text) {
  std::stringstream csv;
  WriteTrajectoryCsv(csv, scenario, trajectory, comment);
  if (csv_text) *csv_text = csv.str();
  return ParseReplayTrajectory(csv, source, scenario);
}

std::string ThreeJsPath() {
  const char* path = std::getenv("SPINGRASP_THREE_JS");
  return path && *path ? path : SPINGRASP_THREE_JS_DEFAULT;
}

std::string ReadThreeJs() {
  const std::string path = ThreeJsPath();
  std::ifstream f(path);
  std::stringstream text;
  if (f) text << f.rdbuf();
  if (!f || text.str().find("THREE") == std::string::npos) {
    throw std::invalid_argument("three.js not found at '" + path +
                                "' (Debian's libjs-three, installed by deploy/install-deps.sh; or set SPINGRASP_THREE_JS "
                                "to a three.min.js)");
  }
  return text.str();
}

std::string ReplayPageHtml(const Scenario& scenario, const ReplayTrajectory& trajectory, const std::string& three_js) {
  using nlohmann::json;
  const MultibodyModel& robot = scenario.robot;
  json d;
  d["source"] = trajectory.source;
  d["scenario"] = scenario.name + " (" + scenario.content_hash.substr(0, 12) + ")";
  d["comments"] = trajectory.comments;
  d["tolerance"] = {{"position", scenario.tolerances.pose_position},
                    {"orientation_deg", scenario.tolerances.pose_orientation_deg}};
  json bodies = json::array();
  for (int i = 0; i < robot.num_bodies(); ++i) {
    const Body& b = robot.body(i);
    bodies.push_back({{"name", b.name},
                      {"parent", b.parent},
                      {"X_PJ", PoseJson(b.X_PJ)},
                      {"axis", {b.axis.x(), b.axis.y(), b.axis.z()}}});
  }
  const Frame& tool = robot.frame(scenario.gripper.tool_frame);
  d["robot"] = {{"bodies", bodies}, {"tool", {{"name", tool.name}, {"body", tool.body}, {"X_BF", PoseJson(tool.X_BF)}}}};
  json shapes = json::array();
  for (const CollisionBody& c : scenario.collision_bodies) {
    json s = {{"name", c.name}, {"body", c.on_target ? -1 : c.robot_body}, {"X_BG", PoseJson(c.X_BG)}};
    if (c.shape.kind == CollisionShape::Kind::kBox) {
      s["box"] = {c.shape.box_size.x(), c.shape.box_size.y(), c.shape.box_size.z()};
    } else {
      s["capsule"] = {c.shape.radius, c.shape.length};
    }
    shapes.push_back(s);
  }
  d["shapes"] = shapes;
  const Posed X_GT = scenario.target.X_TG.Inverse();
  d["X_GT"] = PoseJson(X_GT);
  const ServicerManeuverSpec& sm = scenario.servicer_maneuver;
  d["observation_point"] = {sm.observation_point.x(), sm.observation_point.y()};

  // Per sample: the file's columns, the least pair's witness segment and the base's turn from its start.
  const CollisionWorld world(scenario);
  MultibodyData<double> data(robot);
  json t = json::array(), phase = json::array(), base = json::array(), q = json::array(), ee = json::array(),
       grasp = json::array(), distance = json::array(), pair = json::array(), segment = json::array(),
       turn = json::array();
  std::vector<std::string> pair_names;
  const Matrix3d R_OB0 = trajectory.samples.front().X_OB.R;
  for (const ReplaySample& s : trajectory.samples) {
    t.push_back(Rounded(s.t));
    phase.push_back(s.phase);
    AppendPose(base, s.X_OB);
    for (int j = 0; j < s.q.size(); ++j) q.push_back(Rounded(s.q(j)));
    AppendPose(ee, s.X_OE);
    AppendPose(grasp, s.X_OG);
    distance.push_back(Rounded(s.least_distance));
    turn.push_back(Rounded(AngleBetween(R_OB0, s.X_OB.R) * 180.0 / M_PI));
    if (s.least_pair.empty()) {
      pair.push_back(-1);
      for (int i = 0; i < 6; ++i) segment.push_back(0);
      continue;
    }
    auto it = std::find(pair_names.begin(), pair_names.end(), s.least_pair);
    if (it == pair_names.end()) it = pair_names.insert(pair_names.end(), s.least_pair);
    pair.push_back(static_cast<int>(it - pair_names.begin()));
    ForwardKinematics<double>(robot, data, s.X_OB, s.q);
    const Posed X_OT = s.X_OG * X_GT;
    const auto pose_of = [&](int body) {
      const CollisionBody& c = scenario.collision_bodies[body];
      return (c.on_target ? X_OT : data.X_O[c.robot_body]) * c.X_BG;
    };
    const auto [a, b] = PairBodies(scenario, s.least_pair);
    const ShapeDistance sd = world.BodyDistance(a, pose_of(a), b, pose_of(b));
    for (const Vector3d* p : {&sd.p_Oa, &sd.p_Ob})
      for (int i = 0; i < 3; ++i) segment.push_back(Rounded((*p)(i)));
  }
  d["pair_names"] = pair_names;
  d["samples"] = {{"t", t},         {"phase", phase},       {"base", base}, {"q", q},         {"ee", ee},
                  {"grasp", grasp}, {"distance", distance}, {"pair", pair}, {"segment", segment}, {"turn_deg", turn}};
  const std::string title = "SpinGrasp replay: " + trajectory.source;
  return Fill(ReplayPageTemplate(), {{"@TITLE@", svg::XmlEscape(title)},
                                     {"@THREE_JS@", ScriptSafe(three_js)},
                                     {"@DATA@", ScriptSafe(d.dump())},
                                     {"@REPLAY_JS@", ScriptSafe(ReplayScript())}});
}

void WriteReplayPage(const std::string& path, const Scenario& scenario, const ReplayTrajectory& trajectory) {
  WriteFileAtomically(path, ReplayPageHtml(scenario, trajectory, ReadThreeJs()));
}

}  // namespace spingrasp::services
