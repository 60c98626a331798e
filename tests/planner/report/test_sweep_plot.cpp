// The sweep plot: one axis draws a marker per value and breaks its line at a missing one; two axes
// draw one cell per grid point where the data says, coloured by its value on the scale's ends,
// with missing and marked cells told apart; bad data is refused.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <string>

#include "omniplan/report/svg.hpp"
#include "omniplan/report/sweep_plot.hpp"
#include "planner/report/svg_checks.hpp"

using namespace omniplan;
using omniplan::test::count;
using omniplan::test::requireWellFormed;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Cell {
  double x = 0, y = 0;  // the rectangle's top-left corner [px]
  std::string fill;
};

// Every heat-map cell by its tooltip: "<a> = <x>, <b> = <y>: <value>".
std::map<std::string, Cell> cells(const std::string& svg) {
  static const std::regex cell(
      "<g><title>([^<]*)</title>\\n<rect x=\"([-0-9.]+)\" y=\"([-0-9.]+)\"[^>]* fill=\"([^\"]+)\"");
  std::map<std::string, Cell> found;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), cell); it != std::sregex_iterator();
       ++it)
    found[(*it)[1]] = {std::stod((*it)[2]), std::stod((*it)[3]), (*it)[4]};
  return found;
}

}  // namespace

TEST_CASE("sweep plot: one parameter, a line per series with gaps", "[report][sweep]") {
  SweepPlotData data;
  data.title = "test sweep";
  data.axes = {{"mass [kg]", {1, 2, 3, 4, 5}}};
  data.series = {{"static_margin", "N", {1, 2, kNaN, 4, 5}},
                 {"circle_lap_time", "s", {5, 4, 3, 2, 1}}};
  data.marked = {false, false, true, false, false};
  const std::string svg = sweepPlotSvg(data);
  requireWellFormed(svg);
  CHECK(svg.find("nan") == std::string::npos);
  CHECK(count(svg, "<title>mass [kg] = ") == 9);  // a marker per value: 4 + 5
  CHECK(count(svg, "<polyline") == 3);            // the first series broken at its gap
  CHECK(svg.find(">static_margin<") != std::string::npos);
  CHECK(svg.find(">[N]<") != std::string::npos);
  CHECK(svg.find(">invalid<") != std::string::npos);  // the legend of the marked band
}

TEST_CASE("sweep plot: two parameters, a heat map per series", "[report][sweep]") {
  SweepPlotData data;
  data.title = "heat";
  data.axes = {{"a [m]", {0.1, 0.2, 0.3}}, {"b [kg]", {1, 2, 3, 4}}};
  std::vector<double> v;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) v.push_back(10.0 * i + j);
  v[1] = kNaN;  // (0.1, 2): no value
  data.series = {{"metric", "V", v}};
  data.marked.assign(12, false);
  data.marked[11] = true;  // (0.3, 4), the largest value: marked instead
  const std::string svg = sweepPlotSvg(data);
  requireWellFormed(svg);
  const std::map<std::string, Cell> c = cells(svg);
  REQUIRE(c.size() == 12);
  const Cell& lowest = c.at("a [m] = 0.1, b [kg] = 1: 0");
  const Cell& highest = c.at("a [m] = 0.3, b [kg] = 3: 22");  // the largest unmarked value
  CHECK(lowest.fill == svg::scaleColour(0));
  CHECK(highest.fill == svg::scaleColour(1));  // the marked cell's 23 is left out of the scale
  CHECK(c.at("a [m] = 0.1, b [kg] = 2: no value").fill == "#eeeeee");
  CHECK(c.at("a [m] = 0.3, b [kg] = 4: invalid").fill == "#8c8c8c");
  // x grows with the first parameter, y (up) with the second.
  CHECK(c.at("a [m] = 0.2, b [kg] = 1: 10").x > lowest.x);
  CHECK(c.at("a [m] = 0.1, b [kg] = 3: 2").y < lowest.y);
  CHECK(svg.find("metric [V]") != std::string::npos);  // the colour bar's label
}

TEST_CASE("sweep plot: a series that changes only by round-off gets one colour",
          "[report][sweep]") {
  SweepPlotData data;
  data.axes = {{"a", {1, 2}}, {"b", {1, 2}}};
  data.series = {{"static_margin", "N", {9.81, 9.809999999999999, 9.81, 9.810000000000002}}};
  const std::string svg = sweepPlotSvg(data);
  std::set<std::string> fills;
  for (const auto& [title, cell] : cells(svg)) fills.insert(cell.fill);
  CHECK(fills == std::set<std::string>{svg::scaleColour(0.5)});
  CHECK(svg.find("no value") == std::string::npos);  // no legend entry for what is not there
}

TEST_CASE("sweep plot: data of the wrong shape is refused", "[report][sweep]") {
  SweepPlotData data;
  data.axes = {{"a", {1, 2}}};
  data.series = {{"m", "", {1, 2, 3}}};
  CHECK_THROWS_AS(sweepPlotSvg(data), std::invalid_argument);
  data.series[0].values = {1, 2};
  CHECK_NOTHROW(sweepPlotSvg(data));
  data.marked = {true};
  CHECK_THROWS_AS(sweepPlotSvg(data), std::invalid_argument);
  data.axes.clear();
  CHECK_THROWS_AS(sweepPlotSvg(data), std::invalid_argument);
}
