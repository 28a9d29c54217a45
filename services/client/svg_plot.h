// Dependency-free SVG pictures: line plots (several series, phase bands and separators), histograms in
// stacked panels, and success-rate grids (heat maps with the counts in the cells). Output is one
// standalone SVG document; every text is XML-escaped and every coordinate finite.
//
// The elements carry classes and data-* attributes (plot-area, x-tick/y-tick with data-value, series
// with data-name, separator with data-x, bar with data-lo/data-hi/data-count, cell with
// data-successes/data-trials) so that tests and outside tools can read the numbers back.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace spingrasp::svg {

// Text with &, <, >, " and ' replaced by entities; control characters other than tab and newline,
// which XML 1.0 does not allow, become '?'.
std::string XmlEscape(std::string_view text);

// Tick positions covering [data_lo, data_hi] at a step of 1, 2 or 5 times a power of ten;
// lo <= data_lo and hi >= data_hi. An empty or degenerate range widens to a unit around it.
struct Axis {
  double lo = 0.0, hi = 1.0, step = 0.2;
  std::vector<double> ticks;
};
// Throws std::invalid_argument for non-finite bounds or data_lo > data_hi.
Axis NiceAxis(double data_lo, double data_hi, int target_ticks = 6);

// The data range itself, ticks at the nice step inside it (time axes end where the samples end).
Axis TightAxis(double data_lo, double data_hi, int target_ticks = 6);

// A tick label for value at the given step: as many decimals as the step needs, "-0" printed as "0".
std::string FormatTick(double value, double step);

struct Series {
  std::string name;
  std::vector<double> x, y;
};
struct Separator {  // a dashed vertical line, its label above the plot area
  double x = 0.0;
  std::string label;
};
struct Span {  // a shaded band [x0, x1], its label at the top of the plot area
  double x0 = 0.0, x1 = 0.0;
  std::string label;
};

struct LinePlot {
  std::string title, subtitle, x_label, y_label;
  std::vector<Series> series;
  std::vector<Separator> separators;
  std::vector<Span> spans;
  int width = 1000, height = 560;
};
// One polyline per series with one point per sample, a legend on the right; the x axis spans the
// data (TightAxis), the y axis a nice range around it (NiceAxis). Throws
// std::invalid_argument when a series' x and y differ in length or hold a non-finite value, or a
// separator or span is not finite (the message names the series and the sample). No samples at all:
// a plot with a "no data" message.
std::string RenderLinePlot(const LinePlot& plot);

struct HistogramPanel {
  std::string name;            // the panel's heading
  std::vector<double> edges;   // bins [edges[i], edges[i+1]); the last bin also holds edges.back()
  std::vector<int> counts;     // edges.size() - 1 counts
  std::string note;            // statistics line next to the heading
};
// Equal-width bins with "nice" edges that hold every value (edges.front() <= min, max < edges.back()).
// Throws std::invalid_argument for a non-finite value (naming its index) or bins < 1. No values: no bins.
HistogramPanel BinValues(const std::vector<double>& values, int bins);
// Counts of values in the given edges (the last bin closed); values outside are not counted.
std::vector<int> CountInBins(const std::vector<double>& values, const std::vector<double>& edges);

struct HistogramFigure {
  std::string title, x_label, y_label = "trials";
  std::vector<HistogramPanel> panels;  // stacked top to bottom over one x axis range
  int width = 1000, panel_height = 240;
};
// Throws std::invalid_argument for edges that are not finite and increasing or counts of the wrong
// length or negative. A panel without bins: "no data" in the panel; no panels: "no data" alone.
std::string RenderHistograms(const HistogramFigure& figure);

struct GridCell {
  int successes = 0, trials = 0;
};
struct SuccessGrid {
  std::string name;                                     // the panel's heading
  std::vector<std::string> column_labels, row_labels;   // row 0 is drawn at the bottom
  std::vector<std::vector<GridCell>> cells;             // [row][column]
  std::string note;
};
struct SuccessGridFigure {
  std::string title, x_label, y_label;
  std::vector<SuccessGrid> panels;  // stacked top to bottom
  int width = 1000, panel_height = 300;
};
// Cells coloured by success rate (red 0 % .. green 100 %), "k/n" and the percentage printed in each,
// grey "no trials" for n = 0, and a colour key. Throws std::invalid_argument for a grid whose cells do
// not match its labels or with successes outside [0, trials]. No panels: "no data".
std::string RenderSuccessGrids(const SuccessGridFigure& figure);

}  // namespace spingrasp::svg
