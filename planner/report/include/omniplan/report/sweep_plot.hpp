#pragma once
// Small multiples of values over a grid of one or two parameters, as an SVG document: one
// parameter, a line per series against it; two, a heat map per series with a colour bar.
// Generic: any grid and any series (`omniplan sweep` draws its metrics with it).
#include <string>
#include <vector>

namespace omniplan {

struct SweepPlotAxis {
  std::string label;           // with its unit, e.g. "com_height [m]"
  std::vector<double> values;  // the grid's values along this axis, increasing
};

struct SweepPlotSeries {
  std::string title;  // the panel's title, e.g. "static_margin"
  std::string unit;   // the value axis' (or colour bar's) unit, e.g. "N"
  // One value per grid cell, the first axis outermost (cell k = i1 · n2 + i2); NaN: none.
  std::vector<double> values;
};

struct SweepPlotData {
  std::string title;
  std::vector<SweepPlotAxis> axes;  // one or two
  std::vector<SweepPlotSeries> series;
  // Per cell: drawn as marked (a grey band, or a crossed cell) in every panel, e.g. an invalid
  // vehicle. Empty: none.
  std::vector<bool> marked;
  std::string marked_label = "invalid";  // the legend's word for a marked cell
};

// The SVG text. Cells without a value are left blank (a gap in the line, a pale grey cell).
// Throws std::invalid_argument when the axes are not one or two or a series' length is not the
// grid's.
std::string sweepPlotSvg(const SweepPlotData& data);

}  // namespace omniplan
