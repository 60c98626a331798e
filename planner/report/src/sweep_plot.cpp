#include "omniplan/report/sweep_plot.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "omniplan/report/svg.hpp"

namespace omniplan {
namespace {

constexpr int kColumns = 3;          // panels per row
constexpr double kPanelWidth = 400;  // px per panel, its frame and labels
constexpr double kLineHeight = 290;
constexpr double kHeatHeight = 350;
constexpr double kTop = 78;  // the title and the legend above the panels
const svg::Rect kFrameInPanel{80, 50, 290, 180};
const char* const kNoValueFill = "#eeeeee";
const char* const kMarkedFill = "#8c8c8c";

// The range of the values, a span within round-off of their size taken as none: a metric that
// does not change (9.81 and 9.809999999999999) gets one colour and plain ticks, not noise.
svg::Range valueRange(const std::vector<double>& values) {
  svg::Range r = svg::rangeOf(values);
  if (r.span() <= 1e-9 * std::max(std::abs(r.lo), std::abs(r.hi))) r.hi = r.lo;
  return r;
}

std::string withUnit(const SweepPlotSeries& s) {
  return s.unit.empty() ? s.title : s.title + " [" + s.unit + "]";
}

// Cell edges along an axis: midway between values, the ends half a step out (a single value:
// ±10 % of it, or ±0.5).
std::vector<double> cellEdges(const std::vector<double>& v) {
  std::vector<double> edges;
  if (v.size() == 1) {
    const double d = v[0] == 0 ? 0.5 : std::abs(v[0]) / 10;
    return {v[0] - d, v[0] + d};
  }
  edges.push_back(v[0] - (v[1] - v[0]) / 2);
  for (std::size_t i = 0; i + 1 < v.size(); ++i) edges.push_back((v[i] + v[i + 1]) / 2);
  edges.push_back(v.back() + (v.back() - v[v.size() - 2]) / 2);
  return edges;
}

void linePanel(svg::Document& doc, const svg::Rect& frame, const SweepPlotData& data,
               const SweepPlotSeries& s) {
  const SweepPlotAxis& axis = data.axes[0];
  const std::vector<double> edges = cellEdges(axis.values);
  svg::Plot plot(doc, frame, {edges.front(), edges.back()}, valueRange(s.values).padded(0.08));
  for (std::size_t k = 0; k < data.marked.size(); ++k)
    if (data.marked[k])
      plot.band(edges[k], edges[k + 1], svg::Style::filled(kMarkedFill, "none").withOpacity(0.35));
  plot.axes(axis.label, s.unit.empty() ? "" : "[" + s.unit + "]", s.title);
  // Runs of consecutive values are lines; a cell without a value breaks them.
  const svg::Style line = svg::Style::line("#2166ac", 1.6);
  std::vector<double> xs, ys;
  auto flush = [&] {
    if (xs.size() > 1) plot.line(xs, ys, line);
    xs.clear();
    ys.clear();
  };
  for (std::size_t k = 0; k < s.values.size(); ++k) {
    if (!std::isfinite(s.values[k])) {
      flush();
      continue;
    }
    xs.push_back(axis.values[k]);
    ys.push_back(s.values[k]);
    plot.marker(axis.values[k], s.values[k], 2.5, svg::Style::filled("#2166ac"),
                fmt::format("{} = {:.6g}: {:.6g}", axis.label, axis.values[k], s.values[k]));
  }
  flush();
}

void heatPanel(svg::Document& doc, const svg::Rect& frame, const SweepPlotData& data,
               const SweepPlotSeries& s) {
  const SweepPlotAxis& ax = data.axes[0];
  const SweepPlotAxis& ay = data.axes[1];
  const std::vector<double> ex = cellEdges(ax.values), ey = cellEdges(ay.values);
  svg::Plot plot(doc, frame, {ex.front(), ex.back()}, {ey.front(), ey.back()});
  // The colour scale spans the values of the cells not marked (a marked cell is grey).
  std::vector<double> shown = s.values;
  for (std::size_t k = 0; k < data.marked.size(); ++k)
    if (data.marked[k]) shown[k] = std::nan("");
  const svg::Range values = valueRange(shown);
  const std::size_t n2 = ay.values.size();
  for (std::size_t k = 0; k < s.values.size(); ++k) {
    const std::size_t i = k / n2, j = k % n2;
    const double v = s.values[k];
    const bool marked = k < data.marked.size() && data.marked[k];
    const double t = values.span() > 0 ? (v - values.lo) / values.span() : 0.5;
    const std::string fill = marked             ? kMarkedFill
                             : std::isfinite(v) ? svg::scaleColour(t)
                                                : kNoValueFill;
    doc.beginGroup(fmt::format("{} = {:.6g}, {} = {:.6g}: {}", ax.label, ax.values[i], ay.label,
                               ay.values[j],
                               marked             ? data.marked_label
                               : std::isfinite(v) ? fmt::format("{:.6g}", v)
                                                  : std::string("no value")));
    plot.rect(ex[i], ey[j], ex[i + 1], ey[j + 1], svg::Style::filled(fill, "white", 0.5));
    if (marked) {  // a cross, legible in grey print too
      const svg::Style cross = svg::Style::line("white", 1.2);
      doc.line(plot.px(ex[i]), plot.py(ey[j]), plot.px(ex[i + 1]), plot.py(ey[j + 1]), cross);
      doc.line(plot.px(ex[i]), plot.py(ey[j + 1]), plot.px(ex[i + 1]), plot.py(ey[j]), cross);
    }
    doc.endGroup();
  }
  plot.axes(ax.label, ay.label, s.title, false);  // over the cells: the frame stays visible
  svg::colourBar(doc, {frame.x, frame.bottom() + 62, frame.width, 10}, values, withUnit(s));
}

// "no value" and the marked cells' word, as swatches under the title.
void legend(svg::Document& doc, const SweepPlotData& data) {
  svg::TextStyle s;
  s.size = 11;
  s.fill = "#444";
  double x = 20;
  const double y = 52;
  auto entry = [&](const std::string& fill, const std::string& label, bool cross) {
    doc.rect({x, y - 9, 16, 11}, svg::Style::filled(fill, "#999", 0.5));
    if (cross) {
      doc.line(x, y - 9, x + 16, y + 2, svg::Style::line("white", 1.2));
      doc.line(x, y + 2, x + 16, y - 9, svg::Style::line("white", 1.2));
    }
    doc.text(x + 22, y, label, s);
    x += 40 + svg::textWidth(label, s.size);
  };
  bool missing = false;  // a cell without a value that is not marked
  for (const SweepPlotSeries& series : data.series)
    for (std::size_t k = 0; k < series.values.size(); ++k)
      missing |= !std::isfinite(series.values[k]) && !(k < data.marked.size() && data.marked[k]);
  if (data.axes.size() == 2 && missing) entry(kNoValueFill, "no value", false);
  if (std::count(data.marked.begin(), data.marked.end(), true) > 0)
    entry(kMarkedFill, data.marked_label, data.axes.size() == 2);
  if (data.axes.size() == 1 && missing) {
    s.fill = "#666";
    doc.text(x, y, "a gap in a line: no value there", s);
  }
}

}  // namespace

std::string sweepPlotSvg(const SweepPlotData& data) {
  if (data.axes.empty() || data.axes.size() > 2)
    throw std::invalid_argument("sweepPlotSvg: one or two axes");
  std::size_t cells = 1;
  for (const SweepPlotAxis& a : data.axes) {
    if (a.values.empty()) throw std::invalid_argument("sweepPlotSvg: an axis without values");
    cells *= a.values.size();
  }
  for (const SweepPlotSeries& s : data.series)
    if (s.values.size() != cells)
      throw std::invalid_argument("sweepPlotSvg: series '" + s.title + "' has " +
                                  std::to_string(s.values.size()) + " values for " +
                                  std::to_string(cells) + " cells");
  if (!data.marked.empty() && data.marked.size() != cells)
    throw std::invalid_argument("sweepPlotSvg: marked is not one flag per cell");
  const bool heat = data.axes.size() == 2;
  const double panel_height = heat ? kHeatHeight : kLineHeight;
  const int columns = std::max(1, std::min<int>(kColumns, static_cast<int>(data.series.size())));
  const int rows = (static_cast<int>(data.series.size()) + columns - 1) / columns;
  svg::Document doc(columns * kPanelWidth + 20, kTop + std::max(1, rows) * panel_height);
  svg::TextStyle title;
  title.size = 15;
  title.bold = true;
  doc.text(20, 28, svg::fitText(data.title, doc.width() - 40, title.size, true), title);
  legend(doc, data);
  for (std::size_t k = 0; k < data.series.size(); ++k) {
    const double x = 10 + static_cast<double>(k % columns) * kPanelWidth;
    const double y = kTop + static_cast<double>(k / columns) * panel_height;
    const svg::Rect frame{x + kFrameInPanel.x, y + kFrameInPanel.y, kFrameInPanel.width,
                          heat ? kFrameInPanel.height + 30 : kFrameInPanel.height};
    if (heat)
      heatPanel(doc, frame, data, data.series[k]);
    else
      linePanel(doc, frame, data, data.series[k]);
  }
  return doc.str();
}

}  // namespace omniplan
