// The replay pages (services/client/replay_page.h) as a browser shows them: Debian's chromium, headless
// with software WebGL, loads a page at a time given in its address (#t=SECONDS) and prints the DOM
// once the page's load event has fired; the page sets its state (JSON in #replay-state, data-ready on
// <body>) synchronously before that, so nothing here waits for a clock. The checks hold the page's
// own state (its three.js scene graph: the tool frame posed by the page's forward kinematics) against
// the trajectory file, read here by output_readers.h, apart from the code that wrote either.
#pragma once

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/services/command_support.h"
#include "tests/services/output_readers.h"

namespace spingrasp::services::testing {

inline constexpr char kChromium[] = "/usr/bin/chromium";

struct PageLoad {
  std::string problem;   // empty: the page loaded, reported ready and its state parsed
  nlohmann::json state;  // the page's published state
  std::string dom;
};

inline std::string HtmlUnescaped(std::string text) {
  const std::pair<const char*, const char*> entities[] = {{"&quot;", "\""}, {"&lt;", "<"}, {"&gt;", ">"}, {"&amp;", "&"}};
  for (const auto& [entity, c] : entities) {
    for (std::size_t at = text.find(entity); at != std::string::npos; at = text.find(entity, at + 1)) {
      text.replace(at, std::string(entity).size(), c);
    }
  }
  return text;
}

/// Loads file://<page>#t=<t> in headless chromium (its own profile folder under `scratch`).
inline PageLoad LoadReplayPage(const std::string& page, double t, const std::string& scratch) {
  PageLoad out;
  if (access(kChromium, X_OK) != 0) {
    out.problem = std::string(kChromium) + " is not installed (deploy/install-deps.sh installs Debian's chromium)";
    return out;
  }
  const std::string profile = scratch + "/chromium-profile";
  std::filesystem::create_directories(profile);
  std::ostringstream url;
  url.precision(17);
  url << "file://" << std::filesystem::absolute(page).string() << "#t=" << t;
  // Software WebGL (SwiftShader through ANGLE): no GPU on a build machine. No sandbox: tests run as root.
  const CommandResult r = RunProgram(kChromium, {"chromium", "--headless", "--no-sandbox", "--use-angle=swiftshader",
                                                 "--enable-unsafe-swiftshader", "--no-first-run", "--disable-extensions",
                                                 "--user-data-dir=" + profile, "--window-size=1280,800",
                                                 "--dump-dom", url.str()},
                                     scratch);
  out.dom = r.out;
  if (r.code != 0) {
    out.problem = "chromium exited with " + std::to_string(r.code) + ": " + r.err.substr(0, 2000);
    return out;
  }
  if (out.dom.find("data-ready=\"1\"") == std::string::npos) out.problem = "the page did not report ready; ";
  const std::string open = "<pre id=\"replay-state\" hidden=\"\">";
  const std::size_t begin = out.dom.find(open), end = out.dom.find("</pre>", begin);
  if (begin == std::string::npos || end == std::string::npos) {
    out.problem += "no #replay-state in the DOM";
    return out;
  }
  try {
    out.state = nlohmann::json::parse(HtmlUnescaped(out.dom.substr(begin + open.size(), end - begin - open.size())));
  } catch (const std::exception& e) {
    out.problem += std::string("#replay-state is not JSON: ") + e.what();
    return out;
  }
  if (!out.problem.empty()) out.problem += "state: " + out.state.dump();
  return out;
}

struct Vec {
  double x = 0, y = 0, z = 0;
  Vec operator-(const Vec& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec operator+(const Vec& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec operator*(double s) const { return {s * x, s * y, s * z}; }
  double Dot(const Vec& o) const { return x * o.x + y * o.y + z * o.z; }
  double Norm() const { return std::sqrt(Dot(*this)); }
};
inline Vec VecOf(const nlohmann::json& a) { return {a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>()}; }
inline double AngleDeg(const Vec& a, const Vec& b) {
  return std::acos(std::max(-1.0, std::min(1.0, a.Dot(b) / (a.Norm() * b.Norm())))) * 180.0 / M_PI;
}

/// One row's frame from its columns <stem>px.. <stem>qz: origin and the rotation's columns.
struct FileFrame {
  Vec p, x, y, z;
  Vec Axis(char a) const { return a == 'x' ? x : a == 'y' ? y : z; }
};
inline FileFrame FrameOfRow(const CsvFile& csv, std::size_t row, const std::string& stem) {
  const auto v = [&](const std::string& c) { return std::stod(csv.rows[row].at(static_cast<std::size_t>(csv.Column(stem + c)))); };
  const double w = v("qw"), x = v("qx"), y = v("qy"), z = v("qz");
  FileFrame f;
  f.p = {v("px"), v("py"), v("pz")};
  f.x = {1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)};
  f.y = {2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)};
  f.z = {2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)};
  return f;
}

/// The row of the grasp: the tracking's last (docs/trajectory-format.md: phase 2 ends at the grasp).
inline std::size_t GraspRow(const CsvFile& csv) {
  const int phase = csv.Column("phase");
  std::size_t row = csv.rows.size();
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    if (csv.rows[i].at(static_cast<std::size_t>(phase)) == "2") row = i;
  }
  if (row == csv.rows.size()) throw std::runtime_error("no tracking row");
  return row;
}

/// Every sign of a page that did not show: an error, console messages, a blank canvas.
inline std::vector<std::string> PageShowed(const nlohmann::json& state) {
  std::vector<std::string> problems;
  const auto expect = [&](bool ok, const std::string& what) {
    if (!ok) problems.push_back(what);
  };
  expect(state.at("error").is_null(), "page error: " + state.at("error").dump());
  expect(state.at("console").empty(), "console messages: " + state.at("console").dump());
  // Something besides the background, on more than 1% of the canvas.
  const double painted = state.at("painted_pixels").get<double>(), canvas = state.at("canvas_pixels").get<double>();
  expect(canvas > 0 && painted > 0.01 * canvas, "the canvas is blank: " + std::to_string(painted) + " of " +
                                                    std::to_string(canvas) + " pixels drawn");
  return problems;
}

/// Every disagreement between the page's state at `row` of the trajectory file and the file: the page
/// showed (PageShowed) that row; its tool frame (the page's forward
/// kinematics) is the file's tool frame (the planner's) and its grasp frame the file's; its
/// least-distance segment is as long as the row's distance and joins the named pair.
inline std::vector<std::string> PageAgreesWithRow(const nlohmann::json& state, const CsvFile& csv, std::size_t row) {
  std::vector<std::string> problems;
  const auto expect = [&](bool ok, const std::string& what) {
    if (!ok) problems.push_back(what);
  };
  problems = PageShowed(state);
  expect(state.at("samples").get<std::size_t>() == csv.rows.size(), "the page has " + state.at("samples").dump() +
                                                                         " samples, the file " + std::to_string(csv.rows.size()));
  expect(state.at("sample").get<std::size_t>() == row, "the page shows sample " + state.at("sample").dump() +
                                                           ", not row " + std::to_string(row));
  const FileFrame ee = FrameOfRow(csv, row, "ee_"), grasp = FrameOfRow(csv, row, "grasp_");
  for (const auto& [name, file] : {std::pair<const char*, FileFrame>{"tool", ee}, {"grasp", grasp}}) {
    const nlohmann::json& page = state.at(name);
    const double dp = (VecOf(page.at("p")) - file.p).Norm();
    expect(dp < 1e-6, std::string(name) + " frame: the page's origin is " + std::to_string(dp) + " m from the file's");
    for (const char* axis : {"x", "y", "z"}) {
      const double angle = AngleDeg(VecOf(page.at(axis)), file.Axis(axis[0]));
      expect(angle < 1e-4, std::string(name) + " frame: the page's " + axis + " axis is " + std::to_string(angle) +
                               " deg from the file's");
    }
  }
  const std::string pair = csv.rows[row].at(static_cast<std::size_t>(csv.Column("least_pair")));
  const nlohmann::json& least = state.at("least");
  if (pair.empty()) {
    expect(least.at("pair").is_null(), "the page names a least pair where the file has none");
  } else {
    expect(least.at("pair") == pair, "least pair: the page's " + least.at("pair").dump() + ", the file's " + pair);
    const nlohmann::json& s = least.at("segment");
    const double length =
        (Vec{s.at(3).get<double>(), s.at(4).get<double>(), s.at(5).get<double>()} - VecOf(s)).Norm();
    const double distance = std::stod(csv.rows[row].at(static_cast<std::size_t>(csv.Column("least_distance"))));
    expect(std::abs(length - std::abs(distance)) < 1e-6, "the least-distance segment is " + std::to_string(length) +
                                                             " m long, the row's distance " + std::to_string(distance));
  }
  return problems;
}

}  // namespace spingrasp::services::testing
