// SVG line plots, histograms and success grids (svg_plot.h).
#include "services/client/svg_plot.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace spingrasp::svg {

namespace {

constexpr const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
constexpr const char* kSpanFills[] = {"#eef3fa", "#fbf1e6", "#edf7ed", "#f5eef8"};
constexpr const char* kFont = "font-family=\"DejaVu Sans, Arial, Helvetica, sans-serif\"";

// A coordinate: two decimals are well below a pixel. Callers validate their inputs, so a non-finite
// coordinate here is a bug in this file.
std::string Px(double v) {
  assert(std::isfinite(v));
  if (!std::isfinite(v)) v = 0.0;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// A data value in a data-* attribute: enough digits to read it back exactly.
std::string Exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string Attr(std::string_view s) { return "\"" + XmlEscape(s) + "\""; }

void CheckSize(int width, int height, const char* what) {
  if (width < 300 || height < 200 || width > 20000 || height > 20000) {
    throw std::invalid_argument(std::string(what) + ": picture size " + std::to_string(width) + " x " +
                                std::to_string(height) + " outside [300, 20000] x [200, 20000]");
  }
}

class Document {
 public:
  Document(int width, int height, const std::string& title) : width_(width) {
    o_ << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << width << "\" height=\"" << height
       << "\" viewBox=\"0 0 " << width << " " << height << "\">\n"
       << "<title>" << XmlEscape(title) << "</title>\n"
       << "<rect class=\"background\" x=\"0\" y=\"0\" width=\"" << width << "\" height=\"" << height
       << "\" fill=\"#ffffff\"/>\n";
  }
  std::ostream& out() { return o_; }
  // anchor: start, middle or end; extra: further attributes.
  void Text(double x, double y, std::string_view text, int size, const char* anchor = "start",
            const std::string& extra = "") {
    o_ << "<text x=\"" << Px(x) << "\" y=\"" << Px(y) << "\" font-size=\"" << size << "\" " << kFont
       << " text-anchor=\"" << anchor << "\"" << (extra.empty() ? "" : " ") << extra << ">" << XmlEscape(text)
       << "</text>\n";
  }
  void Line(double x1, double y1, double x2, double y2, const std::string& style) {
    o_ << "<line x1=\"" << Px(x1) << "\" y1=\"" << Px(y1) << "\" x2=\"" << Px(x2) << "\" y2=\"" << Px(y2) << "\" "
       << style << "/>\n";
  }
  void Rect(double x, double y, double w, double h, const std::string& style) {
    o_ << "<rect x=\"" << Px(x) << "\" y=\"" << Px(y) << "\" width=\"" << Px(std::max(0.0, w)) << "\" height=\""
       << Px(std::max(0.0, h)) << "\" " << style << "/>\n";
  }
  // A heading from x to the right edge: its font shrinks (down to 9 px) when its estimated width (0.6 em
  // per character) would not fit.
  void Heading(double x, double y, std::string_view text, int size, const std::string& extra) {
    const double room = width_ - x - 10.0, estimate = 0.6 * size * static_cast<double>(text.size());
    const int fitted = estimate > room ? std::max(9, static_cast<int>(size * room / estimate)) : size;
    Text(x, y, text, fitted, "start", extra);
  }
  std::string Finish() {
    o_ << "</svg>\n";
    return o_.str();
  }

 private:
  std::ostringstream o_;
  int width_;
};

// Linear map from an axis onto [p0, p1] pixels (p1 < p0 for a y axis).
struct Scale {
  Axis axis;
  double p0 = 0, p1 = 1;
  double operator()(double v) const { return p0 + (v - axis.lo) / (axis.hi - axis.lo) * (p1 - p0); }
};

void DrawXTicks(Document& d, const Scale& x, double y_bottom, double y_top, bool grid) {
  for (double t : x.axis.ticks) {
    const double px = x(t);
    d.out() << "<g class=\"x-tick\" data-value=\"" << Exact(t) << "\">\n";
    if (grid) d.Line(px, y_top, px, y_bottom, "stroke=\"#e0e0e0\" stroke-width=\"1\"");
    d.Line(px, y_bottom, px, y_bottom + 5, "stroke=\"#000000\" stroke-width=\"1\"");
    d.Text(px, y_bottom + 18, FormatTick(t, x.axis.step), 12, "middle");
    d.out() << "</g>\n";
  }
}

void DrawYTicks(Document& d, const Scale& y, double x_left, double x_right, bool grid) {
  for (double t : y.axis.ticks) {
    const double py = y(t);
    d.out() << "<g class=\"y-tick\" data-value=\"" << Exact(t) << "\">\n";
    if (grid) d.Line(x_left, py, x_right, py, "stroke=\"#e0e0e0\" stroke-width=\"1\"");
    d.Line(x_left - 5, py, x_left, py, "stroke=\"#000000\" stroke-width=\"1\"");
    d.Text(x_left - 8, py + 4, FormatTick(t, y.axis.step), 12, "end");
    d.out() << "</g>\n";
  }
}

void PlotAreaRect(Document& d, double x, double y, double w, double h) {
  d.out() << "<rect class=\"plot-area\" x=\"" << Px(x) << "\" y=\"" << Px(y) << "\" width=\"" << Px(w)
          << "\" height=\"" << Px(h) << "\" fill=\"none\" stroke=\"#000000\" stroke-width=\"1\"/>\n";
}

void NoData(Document& d, double cx, double cy, const std::string& what) {
  d.Text(cx, cy, what, 16, "middle", "class=\"no-data\" fill=\"#888888\"");
}

void YLabel(Document& d, double x, double y, const std::string& label) {
  d.Text(x, y, label, 13, "middle", "transform=\"rotate(-90 " + Px(x) + " " + Px(y) + ")\"");
}

// Integer ticks from 0 to at least max_count.
Axis CountAxis(int max_count) {
  Axis a = NiceAxis(0.0, std::max(1, max_count), 5);
  if (a.step < 1.0) {
    a.step = 1.0;
    a.lo = 0.0;
    a.hi = std::max(1, max_count);
    a.ticks.clear();
    for (int k = 0; k <= static_cast<int>(a.hi); ++k) a.ticks.push_back(k);
  }
  return a;
}

// Light red (0) - light yellow (0.5) - green (1): black text stays readable on every cell.
std::string RateColour(double rate) {
  const double lo[3] = {244, 109, 67}, mid[3] = {255, 255, 191}, hi[3] = {102, 189, 99};
  const double r = std::clamp(rate, 0.0, 1.0);
  const double* a = r < 0.5 ? lo : mid;
  const double* b = r < 0.5 ? mid : hi;
  const double f = r < 0.5 ? r / 0.5 : (r - 0.5) / 0.5;
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<int>(std::lround(a[0] + f * (b[0] - a[0]))),
                static_cast<int>(std::lround(a[1] + f * (b[1] - a[1]))),
                static_cast<int>(std::lround(a[2] + f * (b[2] - a[2]))));
  return buf;
}

}  // namespace

std::string XmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') {
          out += '?';
        } else {
          out += c;
        }
    }
  }
  return out;
}

Axis NiceAxis(double data_lo, double data_hi, int target_ticks) {
  if (!std::isfinite(data_lo) || !std::isfinite(data_hi) || data_lo > data_hi) {
    throw std::invalid_argument("NiceAxis: range [" + Exact(data_lo) + ", " + Exact(data_hi) +
                                "] is not finite and ordered");
  }
  target_ticks = std::max(2, target_ticks);
  double lo = data_lo, hi = data_hi;
  if (hi - lo <= 1e-12 * std::max(1.0, std::max(std::abs(lo), std::abs(hi)))) {
    lo -= 0.5 * std::max(1.0, std::abs(lo) * 0.1);
    hi += 0.5 * std::max(1.0, std::abs(hi) * 0.1);
  }
  const double raw = (hi - lo) / (target_ticks - 1);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  Axis a;
  a.step = (f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 5.0 ? 5.0 : 10.0) * p;
  long long k_lo = static_cast<long long>(std::floor(lo / a.step));
  long long k_hi = static_cast<long long>(std::ceil(hi / a.step));
  while (static_cast<double>(k_lo) * a.step > lo) --k_lo;
  while (static_cast<double>(k_hi) * a.step < hi) ++k_hi;
  a.lo = static_cast<double>(k_lo) * a.step;
  a.hi = static_cast<double>(k_hi) * a.step;
  for (long long k = k_lo; k <= k_hi; ++k) a.ticks.push_back(static_cast<double>(k) * a.step);
  return a;
}

Axis TightAxis(double data_lo, double data_hi, int target_ticks) {
  Axis a = NiceAxis(data_lo, data_hi, target_ticks);
  if (!(data_hi > data_lo)) return a;  // degenerate: the widened nice range
  a.lo = data_lo;
  a.hi = data_hi;
  const double tol = 1e-9 * a.step;
  a.ticks.erase(std::remove_if(a.ticks.begin(), a.ticks.end(),
                               [&](double t) { return t < data_lo - tol || t > data_hi + tol; }),
                a.ticks.end());
  return a;
}

std::string FormatTick(double value, double step) {
  const int decimals = step > 0 ? std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 12) : 3;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string RenderLinePlot(const LinePlot& plot) {
  CheckSize(plot.width, plot.height, "RenderLinePlot");
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  size_t points = 0;
  for (const Series& s : plot.series) {
    if (s.x.size() != s.y.size()) {
      throw std::invalid_argument("RenderLinePlot: series '" + s.name + "' has " + std::to_string(s.x.size()) +
                                  " x and " + std::to_string(s.y.size()) + " y values");
    }
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        throw std::invalid_argument("RenderLinePlot: series '" + s.name + "' sample " + std::to_string(i) + " is (" +
                                    Exact(s.x[i]) + ", " + Exact(s.y[i]) + "), not finite");
      }
      x_lo = std::min(x_lo, s.x[i]);
      x_hi = std::max(x_hi, s.x[i]);
      y_lo = std::min(y_lo, s.y[i]);
      y_hi = std::max(y_hi, s.y[i]);
    }
    points += s.x.size();
  }
  for (const Separator& s : plot.separators) {
    if (!std::isfinite(s.x)) throw std::invalid_argument("RenderLinePlot: separator '" + s.label + "' is not finite");
  }
  for (const Span& s : plot.spans) {
    if (!std::isfinite(s.x0) || !std::isfinite(s.x1) || s.x0 > s.x1) {
      throw std::invalid_argument("RenderLinePlot: span '" + s.label + "' [" + Exact(s.x0) + ", " + Exact(s.x1) +
                                  "] is not finite and ordered");
    }
  }
  Document d(plot.width, plot.height, plot.title);
  const double left = 80, right = 190, top = plot.subtitle.empty() ? 62 : 78, bottom = 62;
  const double pw = plot.width - left - right, ph = plot.height - top - bottom;
  d.Heading(left, 26, plot.title, 18, "font-weight=\"bold\" class=\"title\"");
  if (!plot.subtitle.empty()) d.Heading(left, 46, plot.subtitle, 12, "fill=\"#444444\" class=\"subtitle\"");
  d.Text(left + pw / 2, plot.height - 16, plot.x_label, 13, "middle", "class=\"x-label\"");
  YLabel(d, 22, top + ph / 2, plot.y_label);
  if (points == 0) {
    PlotAreaRect(d, left, top, pw, ph);
    NoData(d, left + pw / 2, top + ph / 2, "no data");
    return d.Finish();
  }
  for (const Separator& s : plot.separators) x_lo = std::min(x_lo, s.x), x_hi = std::max(x_hi, s.x);
  for (const Span& s : plot.spans) x_lo = std::min(x_lo, s.x0), x_hi = std::max(x_hi, s.x1);
  const Scale X{TightAxis(x_lo, x_hi, 10), left, left + pw};
  const Scale Y{NiceAxis(y_lo, y_hi, 8), top + ph, top};

  for (size_t i = 0; i < plot.spans.size(); ++i) {
    const Span& s = plot.spans[i];
    d.out() << "<g class=\"span\" data-x0=\"" << Exact(s.x0) << "\" data-x1=\"" << Exact(s.x1)
            << "\" data-label=" << Attr(s.label) << ">\n";
    d.Rect(X(s.x0), top, X(s.x1) - X(s.x0), ph,
           std::string("fill=\"") + kSpanFills[i % (sizeof kSpanFills / sizeof *kSpanFills)] + "\"");
    d.Text(0.5 * (X(s.x0) + X(s.x1)), top + 17, s.label, 13, "middle", "fill=\"#333333\" class=\"span-label\"");
    d.out() << "</g>\n";
  }
  DrawXTicks(d, X, top + ph, top, true);
  DrawYTicks(d, Y, left, left + pw, true);
  if (Y.axis.lo < 0 && Y.axis.hi > 0) d.Line(left, Y(0), left + pw, Y(0), "stroke=\"#999999\" stroke-width=\"1\"");
  PlotAreaRect(d, left, top, pw, ph);

  for (size_t i = 0; i < plot.series.size(); ++i) {
    const Series& s = plot.series[i];
    const char* colour = kPalette[i % (sizeof kPalette / sizeof *kPalette)];
    d.out() << "<g class=\"series\" data-name=" << Attr(s.name) << ">\n<polyline class=\"series-line\" fill=\"none\" stroke=\""
            << colour << "\" stroke-width=\"1.6\" stroke-linejoin=\"round\" points=\"";
    for (size_t k = 0; k < s.x.size(); ++k) d.out() << (k ? " " : "") << Px(X(s.x[k])) << "," << Px(Y(s.y[k]));
    d.out() << "\"/>\n";
    if (s.x.size() == 1) {
      d.out() << "<circle cx=\"" << Px(X(s.x[0])) << "\" cy=\"" << Px(Y(s.y[0])) << "\" r=\"2.5\" fill=\"" << colour
              << "\"/>\n";
    }
    d.out() << "</g>\n";
  }
  for (const Separator& s : plot.separators) {
    d.out() << "<g class=\"separator\" data-x=\"" << Exact(s.x) << "\">\n";
    d.Line(X(s.x), top, X(s.x), top + ph, "stroke=\"#333333\" stroke-width=\"1.2\" stroke-dasharray=\"6,4\"");
    d.Text(X(s.x), top - 6, s.label, 12, "middle", "class=\"separator-label\"");
    d.out() << "</g>\n";
  }
  d.out() << "<g class=\"legend\">\n";
  const double lx = left + pw + 18;
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const double ly = top + 10 + 20 * static_cast<double>(i);
    d.Line(lx, ly, lx + 24, ly,
           std::string("stroke=\"") + kPalette[i % (sizeof kPalette / sizeof *kPalette)] + "\" stroke-width=\"2.5\"");
    d.Text(lx + 30, ly + 4, plot.series[i].name + (plot.series[i].x.empty() ? " (no samples)" : ""), 12);
  }
  d.out() << "</g>\n";
  return d.Finish();
}

HistogramPanel BinValues(const std::vector<double>& values, int bins) {
  if (bins < 1) throw std::invalid_argument("BinValues: bins = " + std::to_string(bins) + ", need at least 1");
  HistogramPanel p;
  if (values.empty()) return p;
  double lo = values[0], hi = values[0];
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw std::invalid_argument("BinValues: value " + std::to_string(i) + " is " + Exact(values[i]) + ", not finite");
    }
    lo = std::min(lo, values[i]);
    hi = std::max(hi, values[i]);
  }
  // Bin width: the nice step for about `bins` intervals; edges on multiples of it.
  const double width = NiceAxis(lo, hi, bins + 1).step;
  long long k0 = static_cast<long long>(std::floor(lo / width));
  while (static_cast<double>(k0) * width > lo) --k0;
  long long k1 = k0 + 1;
  while (static_cast<double>(k1) * width <= hi) ++k1;  // hi lies strictly inside the last bin
  for (long long k = k0; k <= k1; ++k) p.edges.push_back(static_cast<double>(k) * width);
  p.counts = CountInBins(values, p.edges);
  return p;
}

std::vector<int> CountInBins(const std::vector<double>& values, const std::vector<double>& edges) {
  std::vector<int> counts(edges.size() < 2 ? 0 : edges.size() - 1, 0);
  if (counts.empty()) return counts;
  for (double v : values) {
    if (!(v >= edges.front() && v <= edges.back())) continue;
    size_t b = static_cast<size_t>(std::upper_bound(edges.begin(), edges.end(), v) - edges.begin());
    b = std::min(counts.size(), std::max<size_t>(1, b)) - 1;
    ++counts[b];
  }
  return counts;
}

std::string RenderHistograms(const HistogramFigure& f) {
  const int n_panels = static_cast<int>(f.panels.size());
  const double left = 80, right = 40, top = 50, bottom = 44;
  const int height = static_cast<int>(top + bottom) + std::max(1, n_panels) * f.panel_height;
  CheckSize(f.width, height, "RenderHistograms");
  if (f.panel_height < 120) throw std::invalid_argument("RenderHistograms: panel_height below 120");
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  for (const HistogramPanel& p : f.panels) {
    if (p.edges.empty() && p.counts.empty()) continue;
    if (p.edges.size() < 2 || p.counts.size() != p.edges.size() - 1) {
      throw std::invalid_argument("RenderHistograms: panel '" + p.name + "' has " + std::to_string(p.edges.size()) +
                                  " edges and " + std::to_string(p.counts.size()) + " counts");
    }
    for (size_t i = 0; i < p.edges.size(); ++i) {
      if (!std::isfinite(p.edges[i]) || (i > 0 && !(p.edges[i] > p.edges[i - 1]))) {
        throw std::invalid_argument("RenderHistograms: panel '" + p.name + "' edge " + std::to_string(i) + " (" +
                                    Exact(p.edges[i]) + ") is not finite and increasing");
      }
    }
    for (int c : p.counts) {
      if (c < 0) throw std::invalid_argument("RenderHistograms: panel '" + p.name + "' has a negative count");
    }
    x_lo = std::min(x_lo, p.edges.front());
    x_hi = std::max(x_hi, p.edges.back());
  }
  Document d(f.width, height, f.title);
  const double pw = f.width - left - right;
  d.Heading(left, 26, f.title, 18, "font-weight=\"bold\" class=\"title\"");
  d.Text(left + pw / 2, height - 12, f.x_label, 13, "middle", "class=\"x-label\"");
  if (n_panels == 0 || !std::isfinite(x_lo)) {
    PlotAreaRect(d, left, top + 24, pw, f.panel_height - 64);
    NoData(d, left + pw / 2, top + 24 + (f.panel_height - 64) / 2.0, "no data");
    return d.Finish();
  }
  const Axis x_axis = NiceAxis(x_lo, x_hi, 10);
  for (int i = 0; i < n_panels; ++i) {
    const HistogramPanel& p = f.panels[i];
    const double ptop = top + i * f.panel_height + 24, ph = f.panel_height - 64.0;
    d.out() << "<g class=\"histogram-panel\" data-name=" << Attr(p.name) << ">\n";
    d.Heading(left, ptop - 8, p.name + (p.note.empty() ? "" : "   " + p.note), 13, "class=\"panel-title\"");
    YLabel(d, 22, ptop + ph / 2, f.y_label);
    if (p.counts.empty()) {
      PlotAreaRect(d, left, ptop, pw, ph);
      NoData(d, left + pw / 2, ptop + ph / 2, "no data");
      d.out() << "</g>\n";
      continue;
    }
    const Scale X{x_axis, left, left + pw};
    // Head room above the tallest bar for its count.
    const int tallest = *std::max_element(p.counts.begin(), p.counts.end());
    const Scale Y{CountAxis(tallest + std::max(1, tallest / 8)), ptop + ph, ptop};
    DrawYTicks(d, Y, left, left + pw, true);
    for (size_t b = 0; b < p.counts.size(); ++b) {
      const double x0 = X(p.edges[b]), x1 = X(p.edges[b + 1]);
      d.out() << "<g class=\"bar\" data-lo=\"" << Exact(p.edges[b]) << "\" data-hi=\"" << Exact(p.edges[b + 1])
              << "\" data-count=\"" << p.counts[b] << "\">\n";
      d.Rect(x0 + 0.5, Y(p.counts[b]), x1 - x0 - 1.0, Y(0) - Y(p.counts[b]),
             "fill=\"#4c78a8\" stroke=\"#2f4b6e\" stroke-width=\"0.5\"");
      if (p.counts[b] > 0) d.Text(0.5 * (x0 + x1), Y(p.counts[b]) - 3, std::to_string(p.counts[b]), 10, "middle");
      d.out() << "</g>\n";
    }
    DrawXTicks(d, X, ptop + ph, ptop, false);
    PlotAreaRect(d, left, ptop, pw, ph);
    d.out() << "</g>\n";
  }
  return d.Finish();
}

std::string RenderSuccessGrids(const SuccessGridFigure& f) {
  const int n_panels = static_cast<int>(f.panels.size());
  size_t longest = 0;
  for (const SuccessGrid& g : f.panels)
    for (const std::string& l : g.row_labels) longest = std::max(longest, l.size());
  // Room for the row labels (about 7 px per character at 12 px) and the rotated y label.
  const double left = std::clamp(50.0 + 7.0 * static_cast<double>(longest), 110.0, 0.4 * f.width), right = 130,
               top = 50, bottom = 44;
  const int height = static_cast<int>(top + bottom) + std::max(1, n_panels) * f.panel_height;
  CheckSize(f.width, height, "RenderSuccessGrids");
  if (f.panel_height < 120) throw std::invalid_argument("RenderSuccessGrids: panel_height below 120");
  for (const SuccessGrid& g : f.panels) {
    if (g.row_labels.empty() || g.column_labels.empty() || g.cells.size() != g.row_labels.size()) {
      throw std::invalid_argument("RenderSuccessGrids: grid '" + g.name + "' has " + std::to_string(g.cells.size()) +
                                  " rows of cells for " + std::to_string(g.row_labels.size()) + " row labels and " +
                                  std::to_string(g.column_labels.size()) + " columns");
    }
    for (size_t r = 0; r < g.cells.size(); ++r) {
      if (g.cells[r].size() != g.column_labels.size()) {
        throw std::invalid_argument("RenderSuccessGrids: grid '" + g.name + "' row " + std::to_string(r) + " has " +
                                    std::to_string(g.cells[r].size()) + " cells for " +
                                    std::to_string(g.column_labels.size()) + " columns");
      }
      for (const GridCell& c : g.cells[r]) {
        if (c.trials < 0 || c.successes < 0 || c.successes > c.trials) {
          throw std::invalid_argument("RenderSuccessGrids: grid '" + g.name + "' has a cell with " +
                                      std::to_string(c.successes) + " successes of " + std::to_string(c.trials) +
                                      " trials");
        }
      }
    }
  }
  Document d(f.width, height, f.title);
  const double pw = f.width - left - right;
  d.Heading(24, 26, f.title, 18, "font-weight=\"bold\" class=\"title\"");
  d.Text(left + pw / 2, height - 12, f.x_label, 13, "middle", "class=\"x-label\"");
  if (n_panels == 0) {
    PlotAreaRect(d, left, top + 24, pw, f.panel_height - 64);
    NoData(d, left + pw / 2, top + 24 + (f.panel_height - 64) / 2.0, "no data");
    return d.Finish();
  }
  // Colour key.
  d.out() << "<g class=\"colour-key\">\n";
  const double kx = left + pw + 24;
  d.Text(kx, top + 16, "success rate", 12);
  for (int k = 0; k <= 4; ++k) {
    const double ky = top + 26 + 22 * k;
    d.Rect(kx, ky, 22, 18, "fill=\"" + RateColour(1.0 - 0.25 * k) + "\" stroke=\"#666666\" stroke-width=\"0.5\"");
    d.Text(kx + 28, ky + 13, std::to_string(100 - 25 * k) + " %", 12);
  }
  d.Rect(kx, top + 26 + 22 * 5, 22, 18, "fill=\"#e8e8e8\" stroke=\"#666666\" stroke-width=\"0.5\"");
  d.Text(kx + 28, top + 26 + 22 * 5 + 13, "no trials", 12);
  d.out() << "</g>\n";
  for (int i = 0; i < n_panels; ++i) {
    const SuccessGrid& g = f.panels[i];
    const double ptop = top + i * f.panel_height + 24, ph = f.panel_height - 64.0;
    const size_t rows = g.row_labels.size(), cols = g.column_labels.size();
    const double cw = pw / static_cast<double>(cols), ch = ph / static_cast<double>(rows);
    const int font = static_cast<int>(std::clamp(std::min(ch / 3.2, cw / 5.0), 8.0, 14.0));
    d.out() << "<g class=\"grid-panel\" data-name=" << Attr(g.name) << ">\n";
    d.Heading(left, ptop - 8, g.name + (g.note.empty() ? "" : "   " + g.note), 13, "class=\"panel-title\"");
    if (!f.y_label.empty()) YLabel(d, 20, ptop + ph / 2, f.y_label);
    for (size_t r = 0; r < rows; ++r) {
      const double y = ptop + ph - static_cast<double>(r + 1) * ch;
      d.Text(left - 8, y + ch / 2 + 4, g.row_labels[r], 12, "end", "class=\"row-label\"");
      for (size_t c = 0; c < cols; ++c) {
        const GridCell& cell = g.cells[r][c];
        const double x = left + static_cast<double>(c) * cw;
        d.out() << "<g class=\"cell\" data-row=\"" << r << "\" data-column=\"" << c << "\" data-successes=\""
                << cell.successes << "\" data-trials=\"" << cell.trials << "\">\n";
        const double rate = cell.trials > 0 ? static_cast<double>(cell.successes) / cell.trials : 0.0;
        d.Rect(x, y, cw, ch,
               "fill=\"" + (cell.trials > 0 ? RateColour(rate) : std::string("#e8e8e8")) +
                   "\" stroke=\"#ffffff\" stroke-width=\"2\"");
        if (cell.trials > 0) {
          d.Text(x + cw / 2, y + ch / 2 - 2, std::to_string(cell.successes) + "/" + std::to_string(cell.trials), font,
                 "middle");
          d.Text(x + cw / 2, y + ch / 2 + font + 1, std::to_string(static_cast<int>(std::lround(100.0 * rate))) + " %",
                 font, "middle", "fill=\"#333333\"");
        } else {
          d.Text(x + cw / 2, y + ch / 2 + 4, "no trials", font, "middle", "fill=\"#777777\"");
        }
        d.out() << "</g>\n";
      }
    }
    for (size_t c = 0; c < cols; ++c) {
      d.Text(left + (static_cast<double>(c) + 0.5) * cw, ptop + ph + 18, g.column_labels[c], 12, "middle",
             "class=\"column-label\"");
    }
    d.out() << "</g>\n";
  }
  return d.Finish();
}

}  // namespace spingrasp::svg
