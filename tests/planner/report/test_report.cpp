// The SVG report and the plot helpers: well-formed, self-contained documents with the pieces a
// reader needs; nice ticks, number formatting and the colour scale checked by their properties.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <png.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <tuple>

#include "grid_layer.hpp"
#include "omniplan/constraints/occupancy_grid.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/occupancy_grid_io.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/simulate.hpp"
#include "omniplan/report/report.hpp"
#include "omniplan/report/svg.hpp"
#include "planner/report/svg_checks.hpp"

using namespace omniplan;
using omniplan::test::count;
using omniplan::test::requireWellFormed;
namespace fs = std::filesystem;

namespace {

// From the map's start: accelerate along the heading for half the time, brake for the rest,
// with a slow turn; voltages from inverse dynamics at the knots.
Trajectory shortRun(const Map& map, double a, double duration, double dt) {
  Trajectory tr;
  tr.map = map.name;
  tr.vehicle = map.vehicle->params();
  tr.stage = "kinodynamic";
  tr.planner = "test";
  tr.reaction_margin = map.limits.reaction_margin;
  tr.voltage_limit = map.limits.voltage;
  SimState s = SimState::Zero();
  s.head<3>() << map.start.x, map.start.y, map.start.theta;
  const int n = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k <= n; ++k) {
    const double t = dt * k;
    const Vec3 v = s.segment<3>(3);
    const Vec3 U = inverseDynamics(*map.vehicle, v, Vec3(t < duration / 2 ? a : -a, 0, 0.3));
    tr.t.push_back(t);
    tr.states.push_back(s.head<6>());
    tr.controls.push_back(U);
    tr.reactions.push_back(reactions(*map.vehicle, v, U));
    if (k == n) break;
    SimulationOptions o;
    o.t_end = t + dt;
    o.sample_interval = dt;
    s = simulate(*map.vehicle, s, t, constantControl(U), {}, o).states.back();
  }
  return tr;
}

}  // namespace

TEST_CASE("nice ticks are round, evenly spaced and cover the range", "[svg]") {
  for (double lo : {-44.8, 0.0, 0.013, -3.0, 7.9, -1e-3})
    for (double span : {0.02, 1.0, 7.9, 12.0, 89.6, 1234.0})
      for (int target : {2, 3, 5, 8}) {
        const double hi = lo + span;
        const std::vector<double> ticks = svg::niceTicks(lo, hi, target);
        INFO("lo " << lo << " hi " << hi << " target " << target);
        REQUIRE(ticks.size() >= 3);
        REQUIRE(ticks.size() <= std::size_t(2 * target + 6));
        const double step = ticks[1] - ticks[0];
        const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
        REQUIRE((std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 ||
                 std::abs(mantissa - 2.5) < 1e-6 || std::abs(mantissa - 5) < 1e-6));
        for (std::size_t k = 0; k < ticks.size(); ++k) {
          REQUIRE(ticks[k] >= lo - 1e-9 * span);
          REQUIRE(ticks[k] <= hi + 1e-9 * span);
          REQUIRE(std::abs(std::remainder(ticks[k], step)) < 1e-6 * step);
          if (k > 0) REQUIRE(ticks[k] - ticks[k - 1] == Approx(step));
        }
        // No room for another tick at either end.
        REQUIRE(ticks.front() - step < lo + 1e-9 * span);
        REQUIRE(ticks.back() + step > hi - 1e-9 * span);
      }
}

TEST_CASE("svg numbers, labels, escaping and colours", "[svg]") {
  REQUIRE(svg::num(3.14159) == "3.14");
  REQUIRE(svg::num(2.0) == "2");
  REQUIRE(svg::num(-0.001) == "0");
  REQUIRE(svg::num(NAN) == "0");
  REQUIRE(svg::tickLabel(2.5, 0.5) == "2.5");
  REQUIRE(svg::tickLabel(10, 5) == "10");
  REQUIRE(svg::tickLabel(0.25, 0.05) == "0.25");
  REQUIRE(svg::escape("a<b & \"c\"") == "a&lt;b &amp; &quot;c&quot;");
  REQUIRE(svg::scaleColour(0) == "#d73027");
  REQUIRE(svg::scaleColour(1) == "#4575b4");
  REQUIRE(svg::scaleColour(-5) == svg::scaleColour(0));
  const std::string colour = svg::scaleColour(0.37);
  REQUIRE(colour.size() == 7);
  REQUIRE(colour[0] == '#');
  REQUIRE(colour.find_first_not_of("0123456789abcdef", 1) == std::string::npos);
}

TEST_CASE("a plot maps data to pixels, equal aspect for maps", "[svg]") {
  svg::Document doc(400, 300);
  const svg::Plot p(doc, {50, 20, 300, 200}, {0, 10}, {-1, 1});
  REQUIRE(p.px(0) == 50);
  REQUIRE(p.px(10) == 350);
  REQUIRE(p.py(-1) == 220);  // y up
  REQUIRE(p.py(1) == 20);
  const svg::Plot m(doc, {50, 20, 300, 200}, {0, 12}, {-3, 3}, true);
  REQUIRE(m.scaleX() == Approx(m.scaleY()));
  REQUIRE(m.frame().width == Approx(300));
  REQUIRE(m.frame().height == Approx(150));
  REQUIRE(m.frame().y == Approx(45));  // centred
}

TEST_CASE("the trajectory report is a well-formed self-contained SVG with every part", "[report]") {
  Map map = loadMap(resolveMapFile("open_field"));
  const Trajectory tr = shortRun(map, 1.0, 3.0, 0.02);
  VerificationReport verification = verifyTrajectory(map, tr);
  ReportOptions options;
  options.footprints = 17;
  const std::string doc = trajectoryReportSvg(map, tr, verification, options);
  requireWellFormed(doc);
  REQUIRE(doc.rfind("<?xml", 0) == 0);
  REQUIRE(doc.find("<svg xmlns=\"http://www.w3.org/2000/svg\"") != std::string::npos);
  REQUIRE(doc.find("href") == std::string::npos);  // nothing external
  REQUIRE(doc.find("nan") == std::string::npos);
  REQUIRE(doc.find("inf") == std::string::npos);
  REQUIRE(doc.find("open_field") != std::string::npos);
  REQUIRE(doc.find("Normal reactions") != std::string::npos);
  REQUIRE(doc.find("Motor voltages") != std::string::npos);
  REQUIRE(doc.find("\u03b5 = 1.00 N") != std::string::npos);  // the ε line
  REQUIRE(doc.find("+U_max = 40 V") != std::string::npos);    // the voltage limits
  REQUIRE(doc.find("Friction needed") == std::string::npos);  // no μ on this map
  REQUIRE(count(doc, "<title>t = ") == 17);                   // the footprints
  REQUIRE(doc.find(verification.passed ? "PASSED" : "FAILED") != std::string::npos);

  map.limits.friction = 1.0;
  verification = verifyTrajectory(map, tr);
  const std::string with_friction = trajectoryReportSvg(map, tr, verification, options);
  requireWellFormed(with_friction);
  REQUIRE(with_friction.find("Friction needed") != std::string::npos);
  REQUIRE(with_friction.find("\u03bc = 1.00") != std::string::npos);

  // A map with every obstacle type draws each of them.
  const Map slalom = loadMap(resolveMapFile("slalom"));
  const std::string on_slalom = trajectoryReportSvg(slalom, shortRun(slalom, 0.5, 2.0, 0.05),
                                                    verifyTrajectory(slalom, tr), options);
  requireWellFormed(on_slalom);
  REQUIRE(count(on_slalom, "<polygon") >= slalom.polygons.size());
  REQUIRE(on_slalom.find("FAILED") != std::string::npos);  // tr does not start on this map
}

TEST_CASE("the report file is written atomically", "[report]") {
  const Map map = loadMap(resolveMapFile("open_field"));
  const Trajectory tr = shortRun(map, 1.0, 1.0, 0.05);
  const VerificationReport verification = verifyTrajectory(map, tr);
  const fs::path dir =
      fs::temp_directory_path() / ("omniplan_test_report_" + std::to_string(::getpid()));
  const fs::path file = dir / "sub" / "report.svg";
  writeReport(file.string(), map, tr, verification);
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  REQUIRE(text.str() == trajectoryReportSvg(map, tr, verification));
  for (const auto& entry : fs::directory_iterator(file.parent_path()))
    REQUIRE(entry.path().filename() == "report.svg");
  fs::remove_all(dir);
}

TEST_CASE("the report shows waypoints, passage times, heading rules and the caps", "[report]") {
  const Map plain = loadMap(resolveMapFile("open_field"));
  Trajectory tr = shortRun(plain, 1.0, 3.0, 0.02);
  ReportOptions options;
  options.footprints = 17;
  const std::string before = trajectoryReportSvg(plain, tr, verifyTrajectory(plain, tr), options);
  REQUIRE(before.find("W1") == std::string::npos);
  REQUIRE(before.find("max_speed") == std::string::npos);
  REQUIRE(count(before, "#c2185b") == 0);  // no heading rule, no rule arrows

  Map map = plain;
  MapWaypoint first, second;
  first.x = map.start.x + 1.0;
  first.y = map.start.y;
  first.position_tolerance = 0.2;
  second.x = map.start.x + 2.0;
  second.y = map.start.y + 0.5;
  second.theta = 0.5;
  second.theta_tolerance = 0.25;
  second.stop = true;
  map.waypoints = {first, second};
  map.heading.kind = HeadingRuleKind::kFixed;
  map.heading.theta = 0.2;
  map.heading.tolerance = 0.3;
  map.limits.motion.max_speed = 0.5;
  map.limits.motion.max_yaw_rate = 0.7;
  PolygonObstacle lane;
  lane.vertices = {{map.bounds_min(0) + 0.5, map.bounds_min(1) + 0.5},
                   {map.bounds_max(0) - 0.5, map.bounds_min(1) + 0.5},
                   {map.bounds_max(0) - 0.5, map.bounds_max(1) - 0.5}};
  map.keep_in.push_back(lane);
  tr.waypoint_times = {1.0, 2.0};
  const std::string doc = trajectoryReportSvg(map, tr, verifyTrajectory(map, tr), options);
  requireWellFormed(doc);
  REQUIRE(doc.find("W1 t = 1.00 s") != std::string::npos);  // the passage times
  REQUIRE(doc.find("W2 t = 2.00 s") != std::string::npos);
  REQUIRE(doc.find("waypoint 1: (") != std::string::npos);  // the tolerance disks' titles
  REQUIRE(doc.find("tolerance 0.20 m") != std::string::npos);
  REQUIRE(doc.find("theta 0.50 \u00b1 0.25 rad, stop") != std::string::npos);
  REQUIRE(doc.find("max_speed = 0.50 m/s") != std::string::npos);  // the caps' lines
  REQUIRE(doc.find("max_yaw_rate = 0.70 rad/s") != std::string::npos);
  // A fixed rule asks for a heading everywhere: one rule arrow per footprint.
  REQUIRE(count(doc, "#c2185b") == 17);
  REQUIRE(count(doc, "<polygon") == count(before, "<polygon") + 1);  // the keep-in outline
}

namespace {

// The value of attribute `name` in the element that starts at `at`.
std::string attribute(const std::string& doc, std::size_t at, const std::string& name) {
  const std::size_t end = doc.find('>', at);
  const std::size_t p = doc.find(" " + name + "=\"", at);
  REQUIRE(p < end);
  const std::size_t from = p + name.size() + 3;
  return doc.substr(from, doc.find('"', from) - from);
}

std::string unbase64(const std::string& text) {
  const std::string digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string bytes;
  unsigned bits = 0, count = 0;
  for (char c : text) {
    if (c == '=') break;
    const std::size_t d = digits.find(c);
    REQUIRE(d != std::string::npos);
    bits = (bits << 6) | static_cast<unsigned>(d);
    count += 6;
    if (count >= 8) {
      count -= 8;
      bytes += static_cast<char>((bits >> count) & 0xff);
    }
  }
  return bytes;
}

struct RgbImage {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // top row first
  unsigned char grey(int column, int row) const {
    const std::size_t k = 3 * (static_cast<std::size_t>(row) * width + column);
    CHECK(rgb[k] == rgb[k + 1]);
    CHECK(rgb[k] == rgb[k + 2]);
    return rgb[k];
  }
};

RgbImage decodePng(const std::string& bytes) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  REQUIRE(png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()));
  image.format = PNG_FORMAT_RGB;
  RgbImage out;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.rgb.resize(PNG_IMAGE_SIZE(image));
  REQUIRE(png_image_finish_read(&image, nullptr, out.rgb.data(), 0, nullptr));
  return out;
}

// The <image> of a drawing: where it lies (px) and its pixels.
struct DrawnImage {
  double x, y, width, height;
  RgbImage pixels;
};

DrawnImage drawnImage(const std::string& doc) {
  const std::size_t at = doc.find("<image");
  REQUIRE(at != std::string::npos);
  CHECK(doc.find("<image", at + 1) == std::string::npos);  // one image
  const std::string href = attribute(doc, at, "href");
  const std::string prefix = "data:image/png;base64,";
  REQUIRE(href.rfind(prefix, 0) == 0);
  return {std::stod(attribute(doc, at, "x")), std::stod(attribute(doc, at, "y")),
          std::stod(attribute(doc, at, "width")), std::stod(attribute(doc, at, "height")),
          decodePng(unbase64(href.substr(prefix.size())))};
}

// A 6 × 4 grid of 0.5 m cells inside open_field's bounds: cell (4, 1) occupied, (1, 2) unknown.
Map mapWithGrid() {
  Map map = loadMap(resolveMapFile("open_field"));
  auto cells = std::make_shared<OccupancyGrid>();
  cells->width = 6;
  cells->height = 4;
  cells->resolution = 0.5;
  cells->origin = map.bounds_min + Eigen::Vector2d(0.25, 0.5);
  cells->data.assign(24, OccupancyGrid::kFree);
  cells->data[1 * 6 + 4] = OccupancyGrid::kOccupied;
  cells->data[2 * 6 + 1] = OccupancyGrid::kUnknown;
  MapGrid grid;
  grid.blocked = std::make_shared<std::vector<std::uint8_t>>(blockedCells(*cells, true));
  grid.cells = cells;
  map.grid = grid;
  return map;
}

}  // namespace

TEST_CASE("the map's occupancy grid is drawn cell for cell on the cells' squares", "[report]") {
  const Map map = mapWithGrid();
  const OccupancyGrid& cells = *map.grid->cells;
  svg::Document doc(800, 600);
  svg::Plot plot = mapPlot(doc, {40, 30, 700, 500}, map);
  drawMap(plot, map);
  const std::string text = doc.str();
  requireWellFormed(text);
  const DrawnImage image = drawnImage(text);
  REQUIRE(image.pixels.width == cells.width);
  REQUIRE(image.pixels.height == cells.height);
  const double pixel_w = image.width / cells.width, pixel_h = image.height / cells.height;
  int dark = 0, grey = 0;
  for (int row = 0; row < cells.height; ++row)
    for (int column = 0; column < cells.width; ++column) {
      // Cell (c, r) covers [origin + c res, origin + (c + 1) res] in x, likewise in y.
      const double wx0 = cells.origin.x() + column * cells.resolution;
      const double wy0 = cells.origin.y() + row * cells.resolution;
      // The image's top row is the grid's top row: image row height − 1 − r.
      const int image_row = cells.height - 1 - row;
      INFO("cell " << column << ", " << row);
      CHECK(image.x + column * pixel_w == Approx(plot.px(wx0)).margin(0.01));
      CHECK(image.x + (column + 1) * pixel_w ==
            Approx(plot.px(wx0 + cells.resolution)).margin(0.01));
      CHECK(image.y + image_row * pixel_h == Approx(plot.py(wy0 + cells.resolution)).margin(0.01));
      CHECK(image.y + (image_row + 1) * pixel_h == Approx(plot.py(wy0)).margin(0.01));
      const unsigned char g = image.pixels.grey(column, image_row);
      const std::int8_t value = cells.at(column, row);
      if (value == OccupancyGrid::kOccupied) {
        CHECK(g == report_grid::kBlockedGrey);
        ++dark;
      } else if (value == OccupancyGrid::kUnknown) {
        CHECK(g == report_grid::kUnknownGrey);  // blocked (unknown counts as an obstacle), grey
        ++grey;
      } else {
        CHECK(g == report_grid::kFreeGrey);
      }
    }
  CHECK(dark == 1);
  CHECK(grey == 1);
  CHECK(report_grid::kBlockedGrey < report_grid::kUnknownGrey);  // dark, light, white
  CHECK(report_grid::kUnknownGrey < report_grid::kFreeGrey);
}

TEST_CASE("the report draws the grid beneath the trajectory, and no image without one",
          "[report]") {
  const Map plain = loadMap(resolveMapFile("open_field"));
  const Trajectory tr = shortRun(plain, 1.0, 2.0, 0.05);
  const VerificationReport verification = verifyTrajectory(plain, tr);
  ReportOptions options;
  options.footprints = 5;
  const std::string without = trajectoryReportSvg(plain, tr, verification, options);
  CHECK(without.find("<image") == std::string::npos);
  const std::string with = trajectoryReportSvg(mapWithGrid(), tr, verification, options);
  requireWellFormed(with);
  const std::size_t image = with.find("<image");
  REQUIRE(image != std::string::npos);
  CHECK(image < with.find("<title>t = "));  // drawn first: beneath the footprints and the path
  CHECK(count(with, "href=") == 1);         // the only reference: the embedded image
}

TEST_CASE("base64 of every tail length, against the RFC 4648 examples", "[report]") {
  CHECK(report_grid::base64("").empty());
  CHECK(report_grid::base64("f") == "Zg==");
  CHECK(report_grid::base64("fo") == "Zm8=");
  CHECK(report_grid::base64("foo") == "Zm9v");
  CHECK(report_grid::base64("foob") == "Zm9vYg==");
  CHECK(report_grid::base64("fooba") == "Zm9vYmE=");
  CHECK(report_grid::base64("foobar") == "Zm9vYmFy");
  const std::string bytes("\xff\x00\x80", 3);
  CHECK(unbase64(report_grid::base64(bytes)) == bytes);
}

TEST_CASE("the warehouse grid's report stays small: under a bit per cell", "[report]") {
  Map map = loadMap(resolveMapFile("open_field"));
  auto cells = std::make_shared<OccupancyGrid>(
      loadOccupancyGrid(std::string(OMNIPLAN_SOURCE_DIR) + "/maps/grid/warehouse.yaml"));
  MapGrid grid;
  grid.blocked = std::make_shared<std::vector<std::uint8_t>>(blockedCells(*cells, true));
  grid.cells = cells;
  const Trajectory tr = shortRun(map, 1.0, 1.0, 0.05);
  const VerificationReport verification = verifyTrajectory(map, tr);  // without the grid's field
  map.grid = grid;
  map.bounds_min = cells->origin;
  map.bounds_max = cells->origin + cells->resolution * Eigen::Vector2d(cells->width, cells->height);
  ReportOptions options;
  options.footprints = 5;
  const std::string doc = trajectoryReportSvg(map, tr, verification, options);
  const DrawnImage image = drawnImage(doc);
  CHECK(image.pixels.width == cells->width);
  CHECK(image.pixels.height == cells->height);
  const double cell_count = static_cast<double>(cells->width) * cells->height;
  INFO("report " << doc.size() << " bytes for " << cell_count << " cells");
  CHECK(static_cast<double>(doc.size()) < cell_count / 8);
}

TEST_CASE("the route table keeps every cell in its column and on the page", "[report]") {
  const Map map = loadMap(resolveMapFile("open_field"));
  const Trajectory tr = shortRun(map, 1.0, 2.0, 0.05);
  ReportOptions options;
  options.footprints = 5;
  const std::string six = "+1@101 -1@102 +1@103 -1@104 +1@105 -1@106";  // six 3-digit entries
  const std::string wide = "+1@1001 -1@1002 +1@1003 -1@1004 +1@1005 -2@1006";
  ReportCandidate a, b, c;
  a.index = 0;
  a.signature = six;
  a.outcome = "verified";
  b.index = 1;
  b.signature = wide;
  b.outcome = std::string(300, 'x');  // far longer than the page
  c.index = 2;
  c.signature = "209 obstacles #3fa9c2";
  c.outcome = "verified";
  c.chosen = true;
  options.candidates = {a, b, c};
  const std::string doc = trajectoryReportSvg(map, tr, verifyTrajectory(map, tr), options);
  requireWellFormed(doc);
  // The table's texts: the header row gives the columns' left edges.
  const std::regex text_element(
      "<text x=\"([0-9.]+)\" y=\"([0-9.]+)\" font-size=\"([0-9.]+)\"([^>]*)>([^<]*)</text>");
  std::vector<std::tuple<double, double, double, bool, std::string>> texts;
  for (std::sregex_iterator m(doc.begin(), doc.end(), text_element), end; m != end; ++m)
    texts.emplace_back(std::stod((*m)[1]), std::stod((*m)[2]), std::stod((*m)[3]),
                       (*m)[4].str().find("font-weight=\"bold\"") != std::string::npos, (*m)[5]);
  const auto header = std::find_if(texts.begin(), texts.end(), [](const auto& t) {
    return std::get<4>(t) == "homotopy signature";
  });
  REQUIRE(header != texts.end());
  const double header_y = std::get<1>(*header);
  std::vector<double> columns;  // from the header's x up to the right-hand plots at x = 860
  for (const auto& t : texts)
    if (std::get<1>(t) == header_y && std::get<0>(t) < 860) columns.push_back(std::get<0>(t));
  REQUIRE(columns.size() == 7);
  int cells = 0;
  std::set<std::string> shown;
  for (const auto& [x, y, size, bold, text] : texts) {
    if (y < header_y || y > header_y + 17 * 3 + 1) continue;
    const auto k = std::find(columns.begin(), columns.end(), x) - columns.begin();
    if (k == 7) continue;  // not the table's
    const double right = k + 1 < 7 ? columns[static_cast<std::size_t>(k) + 1] : 1320.0;
    INFO(text);
    CHECK(x + svg::textWidth(text, size, bold) <= right);
    shown.insert(text);
    ++cells;
  }
  CHECK(cells == 7 * 4);
  CHECK(shown.count(six) == 1);                      // six entries fit whole
  CHECK(shown.count("209 obstacles #3fa9c2") == 1);  // the hashed form, in bold, too
  CHECK(shown.count(wide) == 0);                     // cut short, not drawn over the next column
}
