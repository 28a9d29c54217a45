// The pictures (services/client/svg_plot.h, pictures.h) and spingrasp-plot: the SVG is well-formed
// XML (our own strict checker, and xmllint when installed), the drawn coordinates decode back through
// the axis ticks to the data the test wrote, phase separators sit at the phase boundaries of the
// trajectory the test wrote, histogram and grid counts match counts the test makes by construction,
// bad input fails naming file and line.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "services/client/pictures.h"
#include "services/client/svg_plot.h"
#include "tests/services/xml_check.h"

namespace spingrasp::services {
namespace {

using spingrasp::testing::FindByClass;
using spingrasp::testing::FindByName;
using spingrasp::testing::ParseXml;
using spingrasp::testing::XmlElement;

namespace fs = std::filesystem;

fs::path TempDir() {
  const fs::path d = fs::temp_directory_path() / ("spingrasp_pictures_test_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

// Removes this process's temporary directory when the tests are done.
class TempDirCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("spingrasp_pictures_test_" + std::to_string(getpid())), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const kCleanup = ::testing::AddGlobalTestEnvironment(new TempDirCleanup);

void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

std::string ReadText(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Every coordinate attribute holds finite numbers only.
void ExpectFiniteCoordinates(const XmlElement& e) {
  for (const auto& [key, value] : e.attributes) {
    if (key != "x" && key != "y" && key != "x1" && key != "y1" && key != "x2" && key != "y2" && key != "width" &&
        key != "height" && key != "cx" && key != "cy" && key != "r" && key != "points") {
      continue;
    }
    std::string numbers = value;
    for (char& c : numbers) c = c == ',' ? ' ' : c;
    std::istringstream in(numbers);
    std::string word;
    while (in >> word) {
      char* end = nullptr;
      const double v = std::strtod(word.c_str(), &end);
      EXPECT_TRUE(*end == '\0' && std::isfinite(v)) << e.name << " " << key << "=\"" << word << "\"";
    }
  }
  for (const XmlElement& c : e.children) ExpectFiniteCoordinates(c);
}

// Own parser, then xmllint as a second opinion when the machine has it.
XmlElement WellFormed(const std::string& svg) {
  XmlElement root = ParseXml(svg);
  EXPECT_EQ(root.name, "svg");
  EXPECT_NE(root.Attribute("xmlns"), nullptr);
  ExpectFiniteCoordinates(root);
  if (std::system("command -v xmllint > /dev/null 2>&1") == 0) {
    static int n = 0;
    const fs::path p = TempDir() / ("lint" + std::to_string(n++) + ".svg");
    WriteText(p, svg);
    EXPECT_EQ(std::system(("xmllint --noout '" + p.string() + "'").c_str()), 0) << p;
  }
  return root;
}

double Num(const std::string* s) {
  EXPECT_NE(s, nullptr);
  return s ? std::stod(*s) : std::nan("");
}

std::vector<std::pair<double, double>> Points(const XmlElement& polyline) {
  std::vector<std::pair<double, double>> out;
  std::istringstream in(*polyline.Attribute("points"));
  std::string pair;
  while (in >> pair) {
    const size_t comma = pair.find(',');
    out.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
  }
  return out;
}

// pixel = a + b * value, from the first and last tick of an axis (tick groups hold lines at the tick).
struct Map {
  double a = 0, b = 1;
  double Value(double px) const { return (px - a) / b; }
  double Pixel(double v) const { return a + b * v; }
};
Map TickMap(const XmlElement& root, const std::string& cls, const char* coordinate, std::vector<double>* values) {
  const std::vector<const XmlElement*> ticks = FindByClass(root, cls);
  EXPECT_GE(ticks.size(), 2u) << cls;
  std::vector<double> px;
  for (const XmlElement* t : ticks) {
    values->push_back(Num(t->Attribute("data-value")));
    px.push_back(Num(FindByName(*t, "line").front()->Attribute(coordinate)));
  }
  Map m;
  m.b = (px.back() - px.front()) / (values->back() - values->front());
  m.a = px.front() - m.b * values->front();
  for (size_t i = 0; i < px.size(); ++i) EXPECT_NEAR(m.Pixel((*values)[i]), px[i], 0.02) << cls << " not linear";
  return m;
}

struct Rect {
  double x, y, w, h;
};
Rect PlotArea(const XmlElement& root, size_t index = 0) {
  const auto areas = FindByClass(root, "plot-area");
  EXPECT_GT(areas.size(), index);
  const XmlElement& r = *areas.at(index);
  return {Num(r.Attribute("x")), Num(r.Attribute("y")), Num(r.Attribute("width")), Num(r.Attribute("height"))};
}

// ---- a trajectory file written here -------------------------------------------------------------------

constexpr int kJoints = 7, kSamples = 61, kLastApproach = 20, kLastTracking = 30;
double SampleTime(int i) { return 0.05 * i; }
double Rate(int joint, double t) { return 0.1 * (joint + 1) * std::sin(t + joint); }

std::string TrajectoryCsv() {
  std::ostringstream o;
  o.precision(17);
  o << "# spingrasp trajectory v1; a test file\n# scenario: test\n";
  o << "t,phase,base_px";
  for (int j = 1; j <= kJoints; ++j) o << ",theta" << j;
  for (int j = 1; j <= kJoints; ++j) o << ",theta_dot" << j;
  o << ",least_pair\n";
  for (int i = 0; i < kSamples; ++i) {
    const double t = SampleTime(i);
    o << t << "," << (i <= kLastApproach ? 1 : i <= kLastTracking ? 2 : 3) << ",0.5";
    for (int j = 0; j < kJoints; ++j) o << "," << 0.01 * j;
    for (int j = 0; j < kJoints; ++j) o << "," << Rate(j, t);
    o << ",gripper-target_ring\n";
  }
  return o.str();
}

TEST(XmlCheck, RejectsWhatIsNotWellFormed) {
  EXPECT_NO_THROW(ParseXml("<?xml version=\"1.0\"?>\n<a x=\"1\"><b/>t &amp; &#60; &#x3e;<!-- c --></a>\n"));
  for (const char* bad : {"<a><b></a>", "<a x=1/>", "<a>&foo;</a>", "<a>1 < 2</a>", "<a x=\"1\" x=\"2\"/>",
                          "<a/><b/>", "<a>", "<a x=\"<\"/>", "<a>\x01</a>", "text"}) {
    EXPECT_THROW(ParseXml(bad), std::runtime_error) << bad;
  }
}

TEST(SvgPlot, EscapesText) {
  const std::string nasty = "a<b & \"c\" 'd'> \x02 e";
  svg::LinePlot plot;
  plot.title = nasty;
  plot.series.push_back({nasty, {0, 1}, {0, 1}});
  plot.spans.push_back({0, 0.5, nasty});
  const XmlElement root = WellFormed(svg::RenderLinePlot(plot));
  EXPECT_EQ(FindByName(root, "title").front()->text, "a<b & \"c\" 'd'> ? e");
  EXPECT_EQ(*FindByClass(root, "series").front()->Attribute("data-name"), "a<b & \"c\" 'd'> ? e");
}

TEST(SvgPlot, AxesCoverTheirRangeWithEvenTicks) {
  std::mt19937_64 rng(7);
  for (int k = 0; k < 500; ++k) {
    const double scale = std::pow(10.0, static_cast<int>(rng() % 9) - 4.0);
    const double a = (static_cast<double>(rng() % 20001) - 10000.0) / 1000.0 * scale;
    const double b = a + static_cast<double>(rng() % 10001) / 1000.0 * scale;
    const svg::Axis nice = svg::NiceAxis(a, b, 6);
    EXPECT_LE(nice.lo, a);
    EXPECT_GE(nice.hi, b);
    ASSERT_GE(nice.ticks.size(), 2u) << a << " " << b;
    EXPECT_LE(nice.ticks.size(), 16u) << a << " " << b;
    EXPECT_DOUBLE_EQ(nice.ticks.front(), nice.lo);
    EXPECT_DOUBLE_EQ(nice.ticks.back(), nice.hi);
    for (size_t i = 1; i < nice.ticks.size(); ++i) {
      EXPECT_NEAR(nice.ticks[i] - nice.ticks[i - 1], nice.step, 1e-9 * nice.step);
    }
    const svg::Axis tight = svg::TightAxis(a, b, 6);
    if (b > a) {
      EXPECT_EQ(tight.lo, a);
      EXPECT_EQ(tight.hi, b);
    }
    for (double t : tight.ticks) {
      EXPECT_GE(t, tight.lo - 1e-9 * tight.step);
      EXPECT_LE(t, tight.hi + 1e-9 * tight.step);
    }
  }
  EXPECT_THROW(svg::NiceAxis(1, 0), std::invalid_argument);
  EXPECT_THROW(svg::NiceAxis(0, std::nan("")), std::invalid_argument);
  EXPECT_EQ(svg::FormatTick(-0.0000001, 0.5), "0.0");
  EXPECT_EQ(svg::FormatTick(12.5, 0.5), "12.5");
  EXPECT_EQ(svg::FormatTick(20, 5), "20");
}

TEST(JointProfile, PictureDecodesBackToTheFile) {
  std::istringstream in(TrajectoryCsv());
  const JointProfile p = ParseJointProfile(in, "test.csv");
  ASSERT_EQ(p.t.size(), static_cast<size_t>(kSamples));
  ASSERT_EQ(p.theta_dot.size(), static_cast<size_t>(kJoints));
  ASSERT_EQ(p.phases.size(), 3u);
  EXPECT_EQ(p.phases[0].phase, 1);
  EXPECT_EQ(p.phases[2].phase, 3);
  EXPECT_DOUBLE_EQ(p.phases[0].t_begin, SampleTime(0));
  EXPECT_DOUBLE_EQ(p.phases[1].t_begin, SampleTime(kLastApproach));
  EXPECT_DOUBLE_EQ(p.phases[2].t_begin, SampleTime(kLastTracking));
  EXPECT_DOUBLE_EQ(p.phases[2].t_end, SampleTime(kSamples - 1));

  const std::string svg = JointVelocityProfileSvg(p, "Fig. 3 <test>");
  const XmlElement root = WellFormed(svg);
  std::vector<double> xs, ys;
  const Map X = TickMap(root, "x-tick", "x1", &xs), Y = TickMap(root, "y-tick", "y1", &ys);
  const Rect area = PlotArea(root);

  const auto series = FindByClass(root, "series");
  ASSERT_EQ(series.size(), static_cast<size_t>(kJoints));
  double lo = 1e9, hi = -1e9;
  for (int j = 0; j < kJoints; ++j) {
    EXPECT_EQ(*series[j]->Attribute("data-name"), "joint " + std::to_string(j + 1));
    const auto lines = FindByClass(*series[j], "series-line");
    ASSERT_EQ(lines.size(), 1u);
    const auto pts = Points(*lines.front());
    ASSERT_EQ(pts.size(), static_cast<size_t>(kSamples)) << "joint " << j + 1;
    for (int i = 0; i < kSamples; ++i) {
      const double t = SampleTime(i), v = Rate(j, t);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      // Two decimals of a pixel: the tolerance in data units.
      EXPECT_NEAR(X.Value(pts[i].first), t, 0.006 / std::abs(X.b)) << "joint " << j + 1 << " sample " << i;
      EXPECT_NEAR(Y.Value(pts[i].second), v, 0.006 / std::abs(Y.b)) << "joint " << j + 1 << " sample " << i;
      EXPECT_GE(pts[i].first, area.x - 0.01);
      EXPECT_LE(pts[i].first, area.x + area.w + 0.01);
      EXPECT_GE(pts[i].second, area.y - 0.01);
      EXPECT_LE(pts[i].second, area.y + area.h + 0.01);
    }
  }
  EXPECT_LE(ys.front(), lo);
  EXPECT_GE(ys.back(), hi);
  EXPECT_LE(X.Value(area.x), SampleTime(0) + 1e-9);
  EXPECT_GE(X.Value(area.x + area.w), SampleTime(kSamples - 1) - 1e-9);

  const auto separators = FindByClass(root, "separator");
  ASSERT_EQ(separators.size(), 2u);
  const double boundaries[2] = {SampleTime(kLastApproach), SampleTime(kLastTracking)};
  for (int k = 0; k < 2; ++k) {
    EXPECT_DOUBLE_EQ(Num(separators[k]->Attribute("data-x")), boundaries[k]);
    const XmlElement& line = *FindByName(*separators[k], "line").front();
    EXPECT_NEAR(X.Value(Num(line.Attribute("x1"))), boundaries[k], 0.006 / std::abs(X.b));
    EXPECT_NEAR(Num(line.Attribute("x1")), Num(line.Attribute("x2")), 1e-9);
  }
  std::vector<std::string> labels;
  for (const XmlElement* s : FindByClass(root, "span-label")) labels.push_back(s->text);
  EXPECT_EQ(labels, (std::vector<std::string>{"approach", "tracking", "stabilisation"}));
  EXPECT_EQ(FindByName(root, "title").front()->text, "Fig. 3 <test>");
}

TEST(JointProfile, PlanCsvPhasesFromTheGraspTime) {
  std::ostringstream o;
  o << "# client_id: c\n# status: success\n# grasp_time_s: 12.5\nt_s";
  for (int j = 1; j <= kJoints; ++j) o << ",theta_" << j;
  for (int j = 1; j <= kJoints; ++j) o << ",theta_dot_" << j;
  o << "\n";
  for (int i = 0; i <= 200; ++i) {
    o << 0.1 * i;
    for (int j = 0; j < 2 * kJoints; ++j) o << "," << 0.001 * j * i;
    o << "\n";
  }
  std::istringstream in(o.str());
  ProfileReadOptions options;
  options.tracking_s = 2.0;
  const JointProfile p = ParseJointProfile(in, "plan.csv", options);
  ASSERT_EQ(p.phases.size(), 3u);
  EXPECT_NEAR(p.phases[1].t_begin, 10.5, 1e-12);
  EXPECT_NEAR(p.phases[2].t_begin, 12.5, 1e-12);
  EXPECT_NEAR(p.phases[2].t_end, 20.0, 1e-12);
  EXPECT_NEAR(p.theta_dot[3][100], 0.001 * (kJoints + 3) * 100, 1e-12);  // theta_dot_4 is column 7 + 4
  const XmlElement root = WellFormed(JointVelocityProfileSvg(p));
  EXPECT_EQ(FindByClass(root, "separator").size(), 2u);

  // Without stabilisation the part after the grasp is named for what it is.
  const auto no_p3 = PhasesFromGraspTime(p.t, 12.5, 2.0, false);
  ASSERT_EQ(no_p3.size(), 3u);
  EXPECT_EQ(PhaseName(no_p3[2].phase), "after the grasp");
  // Samples that end at the grasp: no third phase.
  EXPECT_EQ(PhasesFromGraspTime({0, 5, 12.5}, 12.5, 2.5, true).size(), 2u);
}

// The exception's message, or "" when none is thrown.
template <class F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string ProfileError(const std::string& text) {
  return ErrorOf([&] {
    std::istringstream in(text);
    ParseJointProfile(in, "bad.csv");
  });
}

TEST(JointProfile, BadFilesNameFileAndLine) {
  const std::string good = TrajectoryCsv();
  std::vector<std::string> lines;
  std::istringstream split(good);
  for (std::string l; std::getline(split, l);) lines.push_back(l);
  // lines[0..1] comments, lines[2] header (file line 3), lines[3] the first sample (file line 4).
  auto with_line = [&](int file_line, const std::string& replacement) {
    std::vector<std::string> copy = lines;
    copy[file_line - 1] = replacement;
    std::string s;
    for (const std::string& l : copy) s += l + "\n";
    return s;
  };
  auto replace_field = [&](int file_line, int field, const std::string& value) {
    std::vector<std::string> fields;
    std::istringstream f(lines[file_line - 1]);
    for (std::string x; std::getline(f, x, ',');) fields.push_back(x);
    fields[field] = value;
    std::string row;
    for (size_t i = 0; i < fields.size(); ++i) row += (i ? "," : "") + fields[i];
    return with_line(file_line, row);
  };
  const int theta_dot3 = 3 + kJoints + 2;  // t, phase, base_px, theta1..7, then theta_dot1..
  std::string e = ProfileError(replace_field(9, theta_dot3, "nan"));
  EXPECT_NE(e.find("bad.csv:9:"), std::string::npos) << e;
  EXPECT_NE(e.find("theta_dot3"), std::string::npos) << e;
  e = ProfileError(replace_field(12, theta_dot3, "0.1x"));
  EXPECT_NE(e.find("bad.csv:12:"), std::string::npos) << e;
  e = ProfileError(replace_field(7, 0, "inf"));
  EXPECT_NE(e.find("bad.csv:7:"), std::string::npos) << e;
  e = ProfileError(with_line(8, "0.3,1,0.5"));
  EXPECT_NE(e.find("bad.csv:8: 3 fields"), std::string::npos) << e;
  e = ProfileError(replace_field(10, 0, "0"));  // time goes back
  EXPECT_NE(e.find("bad.csv:10:"), std::string::npos) << e;
  EXPECT_NE(e.find("does not increase"), std::string::npos) << e;
  e = ProfileError(replace_field(4 + kLastTracking + 2, 1, "1"));  // phase 3 back to 1
  EXPECT_NE(e.find("bad.csv:" + std::to_string(4 + kLastTracking + 2) + ": phase goes back"), std::string::npos) << e;
  e = ProfileError(replace_field(5, 1, "4"));
  EXPECT_NE(e.find("bad.csv:5: phase"), std::string::npos) << e;
  e = ProfileError("t,phase,base_px\n0,1,2\n");
  EXPECT_NE(e.find("bad.csv:1: no joint-rate columns"), std::string::npos) << e;
  e = ProfileError("# only a comment\ntime,x\n1,2\n");
  EXPECT_NE(e.find("bad.csv:2:"), std::string::npos) << e;
  e = ProfileError(lines[0] + "\n" + lines[2] + "\n");
  EXPECT_NE(e.find("bad.csv: no samples"), std::string::npos) << e;
  e = ProfileError("");
  EXPECT_NE(e.find("bad.csv: no header"), std::string::npos) << e;
  e = ErrorOf([] { ReadJointProfile("/nonexistent/traj.csv"); });
  EXPECT_NE(e.find("/nonexistent/traj.csv"), std::string::npos) << e;
}

TEST(SvgPlot, EmptyAndNonFiniteData) {
  svg::LinePlot plot;
  plot.title = "nothing";
  plot.series.push_back({"joint 1", {}, {}});
  const XmlElement root = WellFormed(svg::RenderLinePlot(plot));
  ASSERT_EQ(FindByClass(root, "no-data").size(), 1u);
  EXPECT_EQ(FindByClass(root, "no-data").front()->text, "no data");

  svg::LinePlot nan_plot;
  nan_plot.series.push_back({"joint 3", {0, 1, 2}, {0, std::nan(""), 1}});
  std::string e = ErrorOf([&] { svg::RenderLinePlot(nan_plot); });
  EXPECT_NE(e.find("'joint 3' sample 1"), std::string::npos) << e;
  nan_plot.series[0].y = {0, 1};
  e = ErrorOf([&] { svg::RenderLinePlot(nan_plot); });
  EXPECT_NE(e.find("3 x and 2 y"), std::string::npos) << e;

  JointProfile empty;
  empty.source = "empty.csv";
  e = ErrorOf([&] { JointVelocityProfileSvg(empty); });
  EXPECT_NE(e.find("empty.csv: no samples"), std::string::npos) << e;

  e = ErrorOf([] { svg::BinValues({1.0, INFINITY}, 5); });
  EXPECT_NE(e.find("value 1"), std::string::npos) << e;
  svg::HistogramFigure none;
  none.title = "no trials";
  EXPECT_EQ(FindByClass(WellFormed(svg::RenderHistograms(none)), "no-data").size(), 1u);
}

TEST(SvgPlot, HistogramBinsHoldEveryValueOnce) {
  std::mt19937_64 rng(11);
  for (int round = 0; round < 20; ++round) {
    const int n = 1 + static_cast<int>(rng() % 300);
    std::vector<double> values;
    for (int i = 0; i < n; ++i) values.push_back(static_cast<double>(rng() >> 11) * 0x1.0p-53 * 37.0 * (round + 1));
    if (round == 0) values.assign(n, 3.0);  // one value repeated: a degenerate range
    const svg::HistogramPanel panel = svg::BinValues(values, 12);
    ASSERT_EQ(panel.counts.size() + 1, panel.edges.size());
    // Each value in exactly one [lo, hi) bin, counted here by a linear scan.
    std::vector<int> expected(panel.counts.size(), 0);
    for (double v : values) {
      int hits = 0;
      for (size_t b = 0; b < expected.size(); ++b) {
        if (v >= panel.edges[b] && v < panel.edges[b + 1]) ++expected[b], ++hits;
      }
      EXPECT_EQ(hits, 1) << v;
    }
    EXPECT_EQ(panel.counts, expected);

    svg::HistogramFigure fig;
    fig.title = "t";
    fig.panels.push_back(panel);
    const XmlElement root = WellFormed(svg::RenderHistograms(fig));
    const auto bars = FindByClass(root, "bar");
    ASSERT_EQ(bars.size(), panel.counts.size());
    int sum = 0;
    for (const XmlElement* b : bars) sum += static_cast<int>(Num(b->Attribute("data-count")));
    EXPECT_EQ(sum, n);
    // Bar heights decode through the y ticks to the counts.
    std::vector<double> ys;
    const Map Y = TickMap(root, "y-tick", "y1", &ys);
    for (size_t b = 0; b < bars.size(); ++b) {
      const XmlElement& r = *FindByName(*bars[b], "rect").front();
      EXPECT_NEAR(Y.Value(Num(r.Attribute("y"))), panel.counts[b], 0.01 / std::abs(Y.b));
      EXPECT_NEAR(Num(r.Attribute("height")), panel.counts[b] * std::abs(Y.b), 0.02);
    }
  }
}

// ---- evaluation CSVs written here ---------------------------------------------------------------------

const char* kTrialHeader =
    "trial,phi1_deg,phi2_deg,phi3_deg,spin_deg_s,mode,rule,status,success,approach_ok,rechecked,recheck_ok,"
    "grasp_time_s,entry_phi1_deg,entry_phi2_deg,entry_phi3_deg,entry_spin_deg_s,key_distance,attempts,lookup_s,"
    "solve_s,validation_s,total_s,gamma_margin,least_distance_m,message";

std::string TrialRow(int trial, double phi1, double phi2, double spin, const std::string& mode, bool success,
                     double total_s, const std::string& message = "\"\"") {
  std::ostringstream o;
  o.precision(17);
  o << trial << "," << phi1 << "," << phi2 << ",10," << spin << "," << mode << ",best-margin,"
    << (success ? "success" : "infeasible") << "," << (success ? 1 : 0) << ",0,0,0,12.5,30,0,0,0,1,1,0.01,"
    << total_s - 0.02 << ",0.01," << total_s << ",1,0.05," << message;
  return o.str();
}

TEST(EvaluationPictures, CountsMatchTheTrialsByConstruction) {
  // Trials at known cell centres: cell (c, r) of the default bins gets (c + 1) * (r + 1) trials of
  // which r succeed in "paper"; "extended" gets one trial per cell, all successes, plus one trial
  // outside the grid.
  const double phi1[3] = {35, 45, 55}, phi2[3] = {7.5, 22.5, 37.5};
  std::ostringstream csv;
  csv << kTrialHeader << "\n";
  int trial = 0, paper_trials = 0;
  std::map<std::pair<int, int>, std::pair<int, int>> expected;  // (column, row) -> (successes, trials)
  std::vector<double> paper_times;
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < (c + 1) * (r + 1); ++k) {
        const bool ok = k < r;
        const double time = 0.5 + 0.37 * trial;
        csv << TrialRow(trial++, phi1[c], phi2[r], -3.5 + k % 8, "paper", ok, time,
                        "\"a, \"\"quoted\"\" message\"")
            << "\n";
        expected[{c, r}].first += ok;
        ++expected[{c, r}].second;
        ++paper_trials;
        paper_times.push_back(time);
      }
    }
  }
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) csv << TrialRow(trial++, phi1[c], phi2[r], 0.5, "extended", true, 2.0) << "\n";
  csv << TrialRow(trial++, 70, 10, 0.5, "extended", false, 3.0) << "\n";
  const int total = trial;

  std::istringstream in(csv.str());
  const std::vector<TrialRecord> trials = ParseTrialCsv(in, "trials.csv");
  ASSERT_EQ(static_cast<int>(trials.size()), total);
  EXPECT_EQ(Configurations(trials), (std::vector<std::string>{"paper / best-margin", "extended / best-margin"}));

  const fs::path dir = TempDir() / "plots";
  const std::vector<std::string> files = WriteEvaluationPictures(trials, dir.string(), "test <evaluation>");
  ASSERT_EQ(files.size(), 3u);

  // Histogram: one panel per configuration, the bars of a panel sum to its trials.
  const XmlElement hist = WellFormed(ReadText(dir / "planning_time_histogram.svg"));
  const auto panels = FindByClass(hist, "histogram-panel");
  ASSERT_EQ(panels.size(), 2u);
  int sums[2] = {0, 0};
  for (int p = 0; p < 2; ++p) {
    for (const XmlElement* b : FindByClass(*panels[p], "bar")) {
      const int count = static_cast<int>(Num(b->Attribute("data-count")));
      sums[p] += count;
      if (p == 0) {  // the paper panel's bars against the test's own count of times in [lo, hi)
        const double lo = Num(b->Attribute("data-lo")), hi = Num(b->Attribute("data-hi"));
        int n = 0;
        for (double t : paper_times) n += (t >= lo && t < hi) ? 1 : 0;
        EXPECT_EQ(count, n) << lo << ".." << hi;
      }
    }
  }
  EXPECT_EQ(sums[0], paper_trials);
  EXPECT_EQ(sums[1], total - paper_trials);
  EXPECT_EQ(sums[0] + sums[1], total);

  // Region grid: every cell as constructed; the outside trial is in the note, not in a cell.
  const XmlElement region = WellFormed(ReadText(dir / "success_by_region.svg"));
  const auto grids = FindByClass(region, "grid-panel");
  ASSERT_EQ(grids.size(), 2u);
  for (const XmlElement* cell : FindByClass(*grids[0], "cell")) {
    const int c = static_cast<int>(Num(cell->Attribute("data-column"))), r = static_cast<int>(Num(cell->Attribute("data-row")));
    const std::pair<int, int> want = expected[std::make_pair(c, r)];
    EXPECT_EQ(Num(cell->Attribute("data-successes")), want.first) << c << "," << r;
    EXPECT_EQ(Num(cell->Attribute("data-trials")), want.second) << c << "," << r;
    // The counts are printed in the cell.
    const std::string printed = std::to_string(want.first) + "/" + std::to_string(want.second);
    bool found = false;
    for (const XmlElement* t : FindByName(*cell, "text")) found = found || t->text == printed;
    EXPECT_TRUE(found) << printed;
  }
  int extended_cells = 0;
  for (const XmlElement* cell : FindByClass(*grids[1], "cell")) extended_cells += static_cast<int>(Num(cell->Attribute("data-trials")));
  EXPECT_EQ(extended_cells, 9);
  EXPECT_NE(FindByClass(*grids[1], "panel-title").front()->text.find("1 outside the grid"), std::string::npos);

  // Spin grid: the rows sum to each configuration's trials.
  const XmlElement spin = WellFormed(ReadText(dir / "success_by_spin.svg"));
  std::map<int, int> per_row;
  for (const XmlElement* cell : FindByClass(spin, "cell")) {
    per_row[static_cast<int>(Num(cell->Attribute("data-row")))] += static_cast<int>(Num(cell->Attribute("data-trials")));
  }
  EXPECT_EQ(per_row[1], paper_trials);  // the first configuration is the top row
  EXPECT_EQ(per_row[0], total - paper_trials);
}

TEST(EvaluationPictures, EmptyEvaluationGivesLabelledEmptyPictures) {
  std::istringstream in(std::string(kTrialHeader) + "\n");
  const std::vector<TrialRecord> trials = ParseTrialCsv(in, "empty.csv");
  EXPECT_TRUE(trials.empty());
  for (const std::string& svg : {PlanningTimeHistogramSvg(trials, "t"), SuccessByRegionSvg(trials, "t"),
                                 SuccessBySpinSvg(trials, "t")}) {
    EXPECT_EQ(FindByClass(WellFormed(svg), "no-data").size(), 1u);
  }
}

TEST(EvaluationPictures, BadTrialCsvNamesFileAndLine) {
  auto error = [](const std::string& text) {
    return ErrorOf([&] {
      std::istringstream in(text);
      ParseTrialCsv(in, "trials.csv");
    });
  };
  const std::string h = std::string(kTrialHeader) + "\n";
  const std::string row = TrialRow(0, 35, 10, 1, "paper", true, 1.0);
  std::string bad_row = row;
  bad_row.replace(bad_row.find(",success,1,"), 11, ",success,2,");
  std::string e = error(h + row + "\n" + bad_row + "\n");
  EXPECT_NE(e.find("trials.csv:3: column success is '2'"), std::string::npos) << e;
  e = error(h + TrialRow(0, 35, 10, 1, "paper", true, 1.0, "\"open") + "\n");
  EXPECT_NE(e.find("trials.csv:2: unterminated"), std::string::npos) << e;
  e = error(h + TrialRow(0, 35, 10, 1, "paper", true, 1.0) + ",extra\n");
  EXPECT_NE(e.find("trials.csv:2:"), std::string::npos) << e;
  e = error("trial,phi1_deg\n0,1\n");
  EXPECT_NE(e.find("trials.csv:1: no column"), std::string::npos) << e;
  e = error(h + TrialRow(0, 35, 10, 1, "paper", true, std::nan("")) + "\n");
  EXPECT_NE(e.find("trials.csv:2: column total_s"), std::string::npos) << e;
}

// ---- spingrasp-plot, the executable ---------------------------------------------------------------

int RunCommand(const std::string& command, std::string* output) {
  const fs::path out = TempDir() / "cmd_output.txt";
  const int status = std::system((command + " > '" + out.string() + "' 2>&1").c_str());
  *output = ReadText(out);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(SpingraspPlot, MakesPicturesAndReportsBadInput) {
  const char* bin = std::getenv("SPINGRASP_BINARY_DIR");
  ASSERT_NE(bin, nullptr);
  const std::string exe = std::string(bin) + "/bin/spingrasp-plot";
  ASSERT_TRUE(fs::exists(exe)) << exe;
  const fs::path dir = TempDir();
  WriteText(dir / "traj.csv", TrajectoryCsv());
  std::string out;
  ASSERT_EQ(RunCommand(exe + " profile '" + (dir / "traj.csv").string() + "' --out '" + (dir / "p.svg").string() + "'", &out), 0)
      << out;
  const XmlElement root = WellFormed(ReadText(dir / "p.svg"));
  EXPECT_EQ(FindByClass(root, "series").size(), static_cast<size_t>(kJoints));
  EXPECT_EQ(FindByClass(root, "separator").size(), 2u);

  std::string bad = TrajectoryCsv();
  bad += "3.05,3,0.5,1,2\n";  // the last line (file line kSamples + 4) is short
  WriteText(dir / "bad.csv", bad);
  EXPECT_EQ(RunCommand(exe + " profile '" + (dir / "bad.csv").string() + "' --out '" + (dir / "b.svg").string() + "'", &out), 2);
  EXPECT_NE(out.find((dir / "bad.csv").string() + ":" + std::to_string(kSamples + 4) + ":"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "b.svg"));

  WriteText(dir / "trials.csv", std::string(kTrialHeader) + "\n" + TrialRow(0, 35, 10, 1, "paper", true, 1.0) + "\n");
  ASSERT_EQ(RunCommand(exe + " evaluation '" + (dir / "trials.csv").string() + "' --dir '" + (dir / "eval").string() + "'", &out),
            0)
      << out;
  for (const char* f : {"planning_time_histogram.svg", "success_by_region.svg", "success_by_spin.svg"}) {
    WellFormed(ReadText(dir / "eval" / f));
  }
  EXPECT_EQ(RunCommand(exe + " --help", &out), 0);
  EXPECT_NE(out.find("profile"), std::string::npos);
  EXPECT_NE(out.find("evaluation"), std::string::npos);
  // Bad arguments: exit 2 as documented, not CLI11's own codes.
  EXPECT_EQ(RunCommand(exe + " profile --no-such-option", &out), 2) << out;
  EXPECT_EQ(RunCommand(exe + " profile '" + (dir / "traj.csv").string() + "'", &out), 2) << out;  // no --out
}

}  // namespace
}  // namespace spingrasp::services
