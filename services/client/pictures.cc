// Joint-velocity profiles and evaluation pictures (pictures.h).
#include "services/client/pictures.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "services/client/svg_plot.h"
#include "services/common/csv_table.h"

namespace spingrasp::services {

namespace {

std::string Short(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// The bin index of v in edges (last bin closed), or -1 outside.
int BinOf(double v, const std::vector<double>& edges) {
  if (edges.size() < 2 || !(v >= edges.front() && v <= edges.back())) return -1;
  const size_t b = static_cast<size_t>(std::upper_bound(edges.begin(), edges.end(), v) - edges.begin());
  return static_cast<int>(std::min(edges.size() - 1, std::max<size_t>(1, b)) - 1);
}

std::vector<std::string> BinLabels(const std::vector<double>& edges, const std::string& unit) {
  std::vector<std::string> out;
  for (size_t i = 0; i + 1 < edges.size(); ++i) {
    out.push_back(Short(edges[i]) + ".." + Short(edges[i + 1]) + (unit.empty() ? "" : " " + unit));
  }
  return out;
}

void CheckEdges(const std::vector<double>& edges, const std::string& what) {
  if (edges.size() < 2) throw std::invalid_argument(what + ": need at least 2 bin edges");
  for (size_t i = 1; i < edges.size(); ++i) {
    if (!std::isfinite(edges[i - 1]) || !std::isfinite(edges[i]) || !(edges[i] > edges[i - 1])) {
      throw std::invalid_argument(what + ": bin edges must be finite and increasing");
    }
  }
}

std::string Percent(int k, int n) {
  return n > 0 ? std::to_string(static_cast<int>(std::lround(100.0 * k / n))) + " %" : "-";
}

}  // namespace

std::string PhaseName(int phase) {
  switch (phase) {
    case 1: return "approach";
    case 2: return "tracking";
    case 3: return "stabilisation";
    default: return "after the grasp";
  }
}

std::vector<PhaseInterval> PhasesFromLabels(const std::vector<double>& t, const std::vector<int>& phase) {
  if (t.size() != phase.size()) {
    throw std::invalid_argument("PhasesFromLabels: " + std::to_string(t.size()) + " times, " +
                                std::to_string(phase.size()) + " phases");
  }
  std::vector<PhaseInterval> out;
  for (size_t i = 0; i < t.size(); ++i) {
    if (phase[i] < 1 || phase[i] > 3) {
      throw std::invalid_argument("PhasesFromLabels: sample " + std::to_string(i) + " has phase " +
                                  std::to_string(phase[i]) + ", not 1..3");
    }
    if (out.empty()) {
      out.push_back({phase[i], t[i], t[i]});
    } else if (phase[i] == out.back().phase) {
      out.back().t_end = t[i];
    } else if (phase[i] > out.back().phase) {
      out.push_back({phase[i], out.back().t_end, t[i]});
    } else {
      throw std::invalid_argument("PhasesFromLabels: sample " + std::to_string(i) + " (t = " + Short(t[i]) +
                                  ") goes back from phase " + std::to_string(out.back().phase) + " to " +
                                  std::to_string(phase[i]));
    }
  }
  return out;
}

std::vector<PhaseInterval> PhasesFromGraspTime(const std::vector<double>& t, double grasp_time_s, double tracking_s,
                                               bool stabilisation_planned) {
  std::vector<PhaseInterval> out;
  if (t.empty() || !std::isfinite(grasp_time_s) || !std::isfinite(tracking_s) || tracking_s < 0) return out;
  const double first = t.front(), last = t.back(), pre_grasp = grasp_time_s - tracking_s;
  const double eps = 1e-9 * std::max(1.0, std::abs(grasp_time_s));
  if (first < pre_grasp - eps) out.push_back({1, first, std::min(pre_grasp, last)});
  if (last > pre_grasp + eps && first < grasp_time_s - eps) {
    out.push_back({2, std::max(first, pre_grasp), std::min(grasp_time_s, last)});
  }
  if (last > grasp_time_s + eps) out.push_back({stabilisation_planned ? 3 : 0, std::max(first, grasp_time_s), last});
  return out;
}

JointProfile ParseJointProfile(std::istream& in, const std::string& name, const ProfileReadOptions& options) {
  const CsvTable table = ReadCsvTable(in, name);
  const bool trajectory_file = HasColumn(table, "t");
  const std::string time_column = trajectory_file ? "t" : "t_s";
  if (!trajectory_file && !HasColumn(table, "t_s")) {
    throw std::invalid_argument(Where(name, table.header_line) +
                                "neither 't' (trajectory file) nor 't_s' (spingrasp-plan --csv) in the header");
  }
  const int tc = Column(table, time_column, name);
  std::vector<int> qd_columns;
  for (int j = 1;; ++j) {
    const std::string c = (trajectory_file ? "theta_dot" : "theta_dot_") + std::to_string(j);
    if (!HasColumn(table, c)) break;
    qd_columns.push_back(Column(table, c, name));
  }
  if (qd_columns.empty()) {
    throw std::invalid_argument(Where(name, table.header_line) + "no joint-rate columns (" +
                                (trajectory_file ? "theta_dot1" : "theta_dot_1") + "...) in the header");
  }
  const int pc = trajectory_file ? Column(table, "phase", name) : -1;
  if (table.rows.empty()) throw std::invalid_argument(name + ": no samples (a header and no rows)");

  JointProfile p;
  p.source = name;
  p.theta_dot.resize(qd_columns.size());
  std::vector<int> phases;
  for (const auto& [line_no, fields] : table.rows) {
    const double t = ParseNumber(fields[tc], time_column, name, line_no);
    if (!p.t.empty() && !(t > p.t.back())) {
      throw std::invalid_argument(Where(name, line_no) + "time " + fields[tc] + " does not increase (previous " +
                                  Short(p.t.back()) + ")");
    }
    p.t.push_back(t);
    for (size_t j = 0; j < qd_columns.size(); ++j) {
      p.theta_dot[j].push_back(ParseNumber(fields[qd_columns[j]], table.header[qd_columns[j]], name, line_no));
    }
    if (pc >= 0) {
      const double ph = ParseNumber(fields[pc], "phase", name, line_no);
      if (ph != 1 && ph != 2 && ph != 3) {
        throw std::invalid_argument(Where(name, line_no) + "phase is '" + fields[pc] + "', not 1, 2 or 3");
      }
      if (!phases.empty() && ph < phases.back()) {
        throw std::invalid_argument(Where(name, line_no) + "phase goes back from " + std::to_string(phases.back()) +
                                    " to " + fields[pc]);
      }
      phases.push_back(static_cast<int>(ph));
    }
  }
  if (trajectory_file) {
    p.phases = PhasesFromLabels(p.t, phases);
  } else {
    p.time_label = "time since the request's epoch [s]";
    for (const std::string& c : table.comments) {
      const std::string key = " grasp_time_s:";
      if (c.rfind(key, 0) != 0) continue;
      const std::string value = c.substr(key.size());
      const double tg = std::strtod(value.c_str(), nullptr);
      if (std::isfinite(tg) && tg > 0) p.phases = PhasesFromGraspTime(p.t, tg, options.tracking_s, true);
    }
  }
  return p;
}

JointProfile ReadJointProfile(const std::string& path, const ProfileReadOptions& options) {
  std::ifstream f(path);
  if (!f) throw std::invalid_argument("cannot read '" + path + "'");
  return ParseJointProfile(f, path, options);
}

std::string JointVelocityProfileSvg(const JointProfile& profile, const std::string& title) {
  if (profile.t.empty()) throw std::invalid_argument("JointVelocityProfileSvg: " + profile.source + ": no samples");
  svg::LinePlot plot;
  plot.title = title;
  plot.x_label = profile.time_label;
  plot.y_label = "joint rate [rad/s]";
  for (size_t j = 0; j < profile.theta_dot.size(); ++j) {
    if (profile.theta_dot[j].size() != profile.t.size()) {
      throw std::invalid_argument("JointVelocityProfileSvg: joint " + std::to_string(j + 1) + " has " +
                                  std::to_string(profile.theta_dot[j].size()) + " samples for " +
                                  std::to_string(profile.t.size()) + " times");
    }
    plot.series.push_back({"joint " + std::to_string(j + 1), profile.t, profile.theta_dot[j]});
  }
  std::string phases;
  for (size_t i = 0; i < profile.phases.size(); ++i) {
    const PhaseInterval& ph = profile.phases[i];
    plot.spans.push_back({ph.t_begin, ph.t_end, PhaseName(ph.phase)});
    if (i > 0) plot.separators.push_back({ph.t_begin, "t = " + Short(ph.t_begin) + " s"});
    phases += (i ? ", " : "") + PhaseName(ph.phase) + " " + Short(ph.t_begin) + "-" + Short(ph.t_end) + " s";
  }
  double peak = 0.0;
  for (const auto& q : profile.theta_dot)
    for (double v : q) peak = std::max(peak, std::abs(v));
  plot.subtitle = profile.source + "; " + std::to_string(profile.t.size()) + " samples; " +
                  (phases.empty() ? "phases not known" : phases) + "; peak |rate| " + Short(peak) + " rad/s";
  return svg::RenderLinePlot(plot);
}

// ---- evaluation ------------------------------------------------------------------------------------

std::vector<TrialRecord> ParseTrialCsv(std::istream& in, const std::string& name) {
  const CsvTable table = ReadCsvTable(in, name);
  const int c_trial = Column(table, "trial", name), c_phi1 = Column(table, "phi1_deg", name),
            c_phi2 = Column(table, "phi2_deg", name), c_phi3 = Column(table, "phi3_deg", name),
            c_spin = Column(table, "spin_deg_s", name), c_mode = Column(table, "mode", name),
            c_rule = Column(table, "rule", name), c_status = Column(table, "status", name),
            c_success = Column(table, "success", name), c_total = Column(table, "total_s", name);
  std::vector<TrialRecord> out;
  for (const auto& [line_no, f] : table.rows) {
    TrialRecord r;
    const double trial = ParseNumber(f[c_trial], "trial", name, line_no);
    if (trial < 0 || trial != std::floor(trial) || trial > 1e9) {
      throw std::invalid_argument(Where(name, line_no) + "column trial is '" + f[c_trial] + "', not a trial index");
    }
    r.trial = static_cast<int>(trial);
    r.phi1_deg = ParseNumber(f[c_phi1], "phi1_deg", name, line_no);
    r.phi2_deg = ParseNumber(f[c_phi2], "phi2_deg", name, line_no);
    r.phi3_deg = ParseNumber(f[c_phi3], "phi3_deg", name, line_no);
    r.spin_deg_s = ParseNumber(f[c_spin], "spin_deg_s", name, line_no);
    r.mode = f[c_mode];
    r.rule = f[c_rule];
    r.status = f[c_status];
    if (f[c_success] != "0" && f[c_success] != "1") {
      throw std::invalid_argument(Where(name, line_no) + "column success is '" + f[c_success] + "', not 0 or 1");
    }
    r.success = f[c_success] == "1";
    r.total_s = ParseNumber(f[c_total], "total_s", name, line_no);
    out.push_back(r);
  }
  return out;
}

std::vector<TrialRecord> ReadTrialCsv(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::invalid_argument("cannot read '" + path + "'");
  return ParseTrialCsv(f, path);
}

std::vector<std::string> Configurations(const std::vector<TrialRecord>& trials) {
  std::vector<std::string> out;
  for (const TrialRecord& t : trials) {
    if (std::find(out.begin(), out.end(), t.Configuration()) == out.end()) out.push_back(t.Configuration());
  }
  return out;
}

std::string PlanningTimeHistogramSvg(const std::vector<TrialRecord>& trials, const std::string& title) {
  svg::HistogramFigure fig;
  fig.title = title;
  fig.x_label = "planning time per trial [s]";
  std::vector<double> all;
  for (const TrialRecord& t : trials) all.push_back(t.total_s);
  // Shared bins over every configuration, so that the panels compare directly.
  const std::vector<double> edges = svg::BinValues(all, std::clamp(static_cast<int>(std::sqrt(all.size())) + 4, 6, 30)).edges;
  for (const std::string& config : Configurations(trials)) {
    std::vector<double> times;
    int successes = 0;
    for (const TrialRecord& t : trials) {
      if (t.Configuration() != config) continue;
      times.push_back(t.total_s);
      successes += t.success ? 1 : 0;
    }
    std::vector<double> sorted = times;
    std::sort(sorted.begin(), sorted.end());
    double sum = 0;
    for (double v : sorted) sum += v;
    const size_t n = sorted.size();
    const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    svg::HistogramPanel panel;
    panel.name = config;
    panel.edges = edges;
    panel.counts = svg::CountInBins(times, edges);
    panel.note = std::to_string(n) + " trials, " + Percent(successes, static_cast<int>(n)) + " success; mean " +
                 Short(sum / n) + " s, median " + Short(median) + " s, max " + Short(sorted.back()) + " s";
    fig.panels.push_back(panel);
  }
  return svg::RenderHistograms(fig);
}

std::string SuccessByRegionSvg(const std::vector<TrialRecord>& trials, const std::string& title, const RegionBins& bins) {
  CheckEdges(bins.phi1_edges, "SuccessByRegionSvg phi1");
  CheckEdges(bins.phi2_edges, "SuccessByRegionSvg phi2");
  svg::SuccessGridFigure fig;
  fig.title = title;
  fig.x_label = "phi1 at the grasp time [deg]";
  fig.y_label = "phi2 [deg]";
  const std::vector<std::string> configs = Configurations(trials);
  fig.panel_height = configs.size() > 2 ? 260 : 320;
  for (const std::string& config : configs) {
    svg::SuccessGrid g;
    g.name = config;
    g.column_labels = BinLabels(bins.phi1_edges, "");
    g.row_labels = BinLabels(bins.phi2_edges, "");
    g.cells.assign(g.row_labels.size(), std::vector<svg::GridCell>(g.column_labels.size()));
    int n = 0, successes = 0, outside = 0;
    for (const TrialRecord& t : trials) {
      if (t.Configuration() != config) continue;
      ++n;
      successes += t.success ? 1 : 0;
      const int c = BinOf(t.phi1_deg, bins.phi1_edges), r = BinOf(t.phi2_deg, bins.phi2_edges);
      if (c < 0 || r < 0) {
        ++outside;
        continue;
      }
      ++g.cells[r][c].trials;
      g.cells[r][c].successes += t.success ? 1 : 0;
    }
    g.note = std::to_string(successes) + "/" + std::to_string(n) + " success (" + Percent(successes, n) + ")" +
             (outside > 0 ? "; " + std::to_string(outside) + " outside the grid" : "");
    fig.panels.push_back(g);
  }
  return svg::RenderSuccessGrids(fig);
}

std::string SuccessBySpinSvg(const std::vector<TrialRecord>& trials, const std::string& title, const RegionBins& bins) {
  CheckEdges(bins.spin_edges, "SuccessBySpinSvg spin");
  svg::SuccessGridFigure fig;
  fig.title = title;
  fig.x_label = "spin rate [deg/s]";
  fig.y_label = "";  // the rows are labelled with their configurations
  const std::vector<std::string> configs = Configurations(trials);
  if (configs.empty()) return svg::RenderSuccessGrids(fig);
  svg::SuccessGrid g;
  g.name = "success rate per spin bin";
  g.column_labels = BinLabels(bins.spin_edges, "");
  // Row 0 is drawn at the bottom: the first configuration goes on top.
  g.row_labels.assign(configs.rbegin(), configs.rend());
  g.cells.assign(configs.size(), std::vector<svg::GridCell>(g.column_labels.size()));
  int outside = 0;
  for (const TrialRecord& t : trials) {
    const size_t row = configs.size() - 1 -
                       static_cast<size_t>(std::find(configs.begin(), configs.end(), t.Configuration()) - configs.begin());
    const int c = BinOf(t.spin_deg_s, bins.spin_edges);
    if (c < 0) {
      ++outside;
      continue;
    }
    ++g.cells[row][c].trials;
    g.cells[row][c].successes += t.success ? 1 : 0;
  }
  if (outside > 0) g.note = std::to_string(outside) + " trials outside the bins";
  fig.panel_height = std::max(200, 90 + 60 * static_cast<int>(configs.size()));
  fig.panels.push_back(g);
  return svg::RenderSuccessGrids(fig);
}

std::vector<std::string> WriteEvaluationPictures(const std::vector<TrialRecord>& trials, const std::string& dir,
                                                 const std::string& title) {
  CheckOutputFolder(dir, "");
  const std::filesystem::path d(dir);
  const std::vector<std::pair<std::string, std::string>> files = {
      {"planning_time_histogram.svg", PlanningTimeHistogramSvg(trials, "Planning time: " + title)},
      {"success_by_region.svg", SuccessByRegionSvg(trials, "Success by region (phi1 x phi2): " + title)},
      {"success_by_spin.svg", SuccessBySpinSvg(trials, "Success by spin rate: " + title)}};
  std::vector<std::string> out;
  for (const auto& [file, content] : files) {
    const std::string path = (d / file).string();
    WriteFileAtomically(path, content);
    out.push_back(path);
  }
  return out;
}

}  // namespace spingrasp::services
