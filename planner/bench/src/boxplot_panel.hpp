#pragma once
// What the per-map and the per-family reports share: a table cell's number, one panel of box
// plots (one per planner). Private to the bench library.
#include <string>
#include <vector>

#include "omniplan/bench/bench.hpp"
#include "omniplan/report/svg.hpp"

namespace omniplan::bench {

// Three significant digits; "–" for no value, "> limit" for a censored percentile (∞ without a
// limit).
std::string tableCell(double value, double limit = kNaN);

struct Panel {
  std::string title;                        // "Time to first solution (solved runs)"
  std::string axis;                         // "time to first solution [s]"
  std::vector<std::vector<double>> values;  // per planner
  std::vector<std::string> notes;           // per planner, under the label ("7/10 solved")
  double reference = kNaN;                  // a dashed horizontal line (the time limit)
  std::string reference_label;
  bool from_zero = true;  // the axis starts at 0 (not for ratios near 1)
};

// One boxplot per planner (Tukey: box Q1..Q3, median, whiskers to the extreme data within
// 1.5 IQR, outliers as circles) on a categorical x axis: planner p at x = p + 1.
void drawPanel(svg::Document& doc, const Panel& panel, const std::vector<std::string>& planners,
               const svg::Rect& frame);

}  // namespace omniplan::bench
