// The pictures' content read back for the end-to-end tests, with the independent XML parser of
// xml_check.h (not the SVG writer): the joint-velocity profile of a plan and the evaluation pictures of
// spingrasp-evaluate --plots. Each check returns its problems, one line each (empty: as expected).
#pragma once

#include <cstdlib>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/services/output_readers.h"
#include "tests/services/xml_check.h"

namespace spingrasp::services::testing {

using spingrasp::testing::FindByClass;
using spingrasp::testing::FindByName;
using spingrasp::testing::ParseXml;
using spingrasp::testing::XmlElement;

inline double AttributeNumber(const XmlElement& e, const std::string& name) {
  const std::string* v = e.Attribute(name);
  if (v == nullptr) throw std::runtime_error("<" + e.name + "> has no " + name);
  return std::stod(*v);
}

// The points of a <polyline>: "x,y x,y ...".
inline std::vector<std::pair<double, double>> PolylinePoints(const XmlElement& polyline) {
  std::vector<std::pair<double, double>> out;
  const std::string* points = polyline.Attribute("points");
  if (points == nullptr) return out;
  std::istringstream in(*points);
  for (std::string pair; in >> pair;) {
    const std::size_t comma = pair.find(',');
    if (comma == std::string::npos) throw std::runtime_error("polyline point '" + pair + "'");
    out.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
  }
  return out;
}

// A joint-velocity profile of `samples` samples: an <svg> root, the title, one series per joint whose
// polyline has a point per sample inside the plot area, the phase names as span labels and a
// separator at each phase boundary.
inline std::vector<std::string> CheckJointProfileSvg(const std::string& svg_text, std::size_t samples,
                                                     const std::vector<std::string>& phases) {
  std::vector<std::string> problems;
  XmlElement root;
  try {
    root = ParseXml(svg_text);
  } catch (const std::exception& e) {
    return {std::string("not well-formed XML: ") + e.what()};
  }
  if (root.name != "svg") problems.push_back("the root element is <" + root.name + ">, not <svg>");
  const auto areas = FindByClass(root, "plot-area");
  if (areas.size() != 1) return {"plot areas: " + std::to_string(areas.size())};
  const double x = AttributeNumber(*areas[0], "x"), y = AttributeNumber(*areas[0], "y");
  const double w = AttributeNumber(*areas[0], "width"), h = AttributeNumber(*areas[0], "height");
  const auto series = FindByClass(root, "series");
  if (series.size() != 7) problems.push_back(std::to_string(series.size()) + " series, not one per joint (7)");
  for (const XmlElement* s : series) {
    std::size_t points = 0;
    for (const XmlElement* line : FindByClass(*s, "series-line")) {
      for (const auto& [px, py] : PolylinePoints(*line)) {
        ++points;
        if (px < x - 0.01 || px > x + w + 0.01 || py < y - 0.01 || py > y + h + 0.01) {
          problems.push_back("a point of " + *s->Attribute("data-name") + " lies outside the plot area");
          break;
        }
      }
    }
    if (points != samples) {
      problems.push_back(*s->Attribute("data-name") + " has " + std::to_string(points) + " points, not " +
                         std::to_string(samples));
    }
  }
  std::vector<std::string> labels;
  for (const XmlElement* l : FindByClass(root, "span-label")) labels.push_back(l->text);
  if (labels != phases) {
    std::string got;
    for (const std::string& l : labels) got += "'" + l + "' ";
    problems.push_back("phase labels " + got);
  }
  const std::size_t separators = FindByClass(root, "separator").size();
  if (separators + 1 != phases.size()) problems.push_back(std::to_string(separators) + " phase separators");
  return problems;
}

// The three pictures of spingrasp-evaluate --plots for `trials` trials of one configuration with
// `successes` successes: the histogram counts every trial's planning time, the region and spin grids
// hold every trial and its success.
inline std::vector<std::string> CheckEvaluationPictures(const std::string& dir, int trials, int successes) {
  std::vector<std::string> problems;
  const auto parse = [&](const std::string& name, XmlElement* root) {
    try {
      *root = ParseXml(ReadText(dir + "/" + name));
      if (root->name != "svg") problems.push_back(name + ": root <" + root->name + ">");
      return true;
    } catch (const std::exception& e) {
      problems.push_back(name + ": " + e.what());
      return false;
    }
  };
  XmlElement histogram, region, spin;
  if (parse("planning_time_histogram.svg", &histogram)) {
    const auto panels = FindByClass(histogram, "histogram-panel");
    if (panels.size() != 1) problems.push_back("histogram panels: " + std::to_string(panels.size()));
    int counted = 0;
    for (const XmlElement* bar : FindByClass(histogram, "bar")) counted += static_cast<int>(AttributeNumber(*bar, "data-count"));
    if (counted != trials) {
      problems.push_back("the histogram counts " + std::to_string(counted) + " plans, not " + std::to_string(trials));
    }
    const auto titles = FindByClass(histogram, "panel-title");
    const std::string note = std::to_string(trials) + " trials, ";
    if (titles.size() != 1 || titles[0]->text.find(note) == std::string::npos) {
      problems.push_back("the histogram's panel title does not say '" + note + "'");
    }
  }
  for (auto& [name, root] : {std::pair<std::string, XmlElement*>{"success_by_region.svg", &region},
                             {"success_by_spin.svg", &spin}}) {
    if (!parse(name, root)) continue;
    const auto grids = FindByClass(*root, "grid-panel");
    if (grids.size() != 1) problems.push_back(name + ": grid panels: " + std::to_string(grids.size()));
    int in_cells = 0, won = 0;
    for (const XmlElement* cell : FindByClass(*root, "cell")) {
      in_cells += static_cast<int>(AttributeNumber(*cell, "data-trials"));
      won += static_cast<int>(AttributeNumber(*cell, "data-successes"));
    }
    if (in_cells != trials) problems.push_back(name + ": cells hold " + std::to_string(in_cells) + " trials, not " + std::to_string(trials));
    if (won != successes) problems.push_back(name + ": cells hold " + std::to_string(won) + " successes, not " + std::to_string(successes));
  }
  return problems;
}

}  // namespace spingrasp::services::testing
