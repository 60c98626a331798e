#include "omniplan/report/report.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "grid_layer.hpp"
#include "omniplan/dynamics/file_io.hpp"
#include "omniplan/dynamics/model.hpp"

namespace omniplan {

using svg::Plot;
using svg::Style;
using svg::TextStyle;

namespace {

const char* const kWheelColours[3] = {"#1b9e77", "#d95f02", "#7570b3"};  // ColorBrewer Dark2
const char* const kSubscripts[3] = {"\u2081", "\u2082", "\u2083"};
const char* const kLimitColour = "#c62828";
const char* const kObstacleFill = "#a7a9ac";
const char* const kObstacleStroke = "#6d6e71";
const char* const kWaypointColour = "#ef6c00";
const char* const kKeepInColour = "#00838f";
const char* const kRuleColour = "#c2185b";  // the heading a rule asks for

// A figure with its unit, "−" for negative numbers.
std::string figure(double x, int decimals, const std::string& unit) {
  std::string s = fmt::format("{:.{}f}", x, decimals);
  if (s[0] == '-') s = "\u2212" + s.substr(1);
  return s + (unit.empty() ? "" : " " + unit);
}

struct Series {
  std::vector<double> t;
  std::vector<double> values[3];
};

void drawViolationBands(Plot& plot, const VerificationReport& verification) {
  for (const Violation& v : verification.violations)
    plot.band(v.t_start, std::max(v.t_end, v.t_start + 1e-3 * plot.xRange().span()),
              Style::filled(kLimitColour).withOpacity(0.12));
}

// The segment that time t belongs to (its end is the first passage time after t).
std::size_t segmentAt(const Trajectory& trajectory, double t) {
  return static_cast<std::size_t>(
      std::lower_bound(trajectory.waypoint_times.begin(), trajectory.waypoint_times.end(), t) -
      trajectory.waypoint_times.begin());
}

void wheelLines(Plot& plot, const Series& s) {
  for (int i = 0; i < 3; ++i) plot.line(s.t, s.values[i], Style::line(kWheelColours[i], 1.4));
}

// "N₁, N₂, N₃" for a symbol, or "wheel 1, ..." for an empty one.
std::vector<Plot::LegendEntry> wheelLegend(const std::string& symbol) {
  std::vector<Plot::LegendEntry> entries;
  for (int i = 0; i < 3; ++i)
    entries.push_back({symbol.empty() ? "wheel " + std::to_string(i + 1) : symbol + kSubscripts[i],
                       Style::line(kWheelColours[i], 2)});
  return entries;
}

// At most ~1000 points of a band's edges: every stride-th sample, and the last.
std::vector<std::size_t> thinned(std::size_t n) {
  std::vector<std::size_t> at;
  const std::size_t stride = std::max<std::size_t>(1, n / 1000);
  for (std::size_t j = 0; j < n; j += stride) at.push_back(j);
  if (n > 0 && at.back() != n - 1) at.push_back(n - 1);
  return at;
}

// Per wheel, the envelope min–max of N_i over the closed-loop runs, in the wheel's colour.
void drawReactionBand(Plot& plot, const ClosedLoopBand& band) {
  const std::vector<std::size_t> at = thinned(band.t.size());
  for (int i = 0; i < 3; ++i) {
    std::vector<svg::Point> edge;
    for (std::size_t j : at) edge.push_back({band.t[j], band.low[j](i)});
    for (auto j = at.rbegin(); j != at.rend(); ++j) edge.push_back({band.t[*j], band.high[*j](i)});
    plot.polygon(edge, Style::filled(kWheelColours[i]).withOpacity(0.22));
  }
}

// The position tracking error of the first (nominal) closed-loop run and its max over all runs.
void drawTrackingPlot(svg::Document& doc, const svg::Rect& frame, const svg::Range& time,
                      const ClosedLoopReport& closed_loop) {
  const ClosedLoopBand& band = closed_loop.band;
  std::vector<double> first_mm, max_mm;
  for (std::size_t j = 0; j < band.t.size(); ++j) {
    first_mm.push_back(1e3 * band.first_tracking[j]);
    max_mm.push_back(1e3 * band.max_tracking[j]);
  }
  const svg::Range range = svg::rangeOf(max_mm).including(0);
  Plot tp(doc, frame, time, {0, range.hi > 0 ? range.hi * 1.08 : 1});
  tp.axes("t [s]", "mm", "Tracking error |p_ref \u2212 p| of the closed loop");
  tp.line(band.t, max_mm, Style::line(kLimitColour, 1.3).dashed("6 3"));
  tp.line(band.t, first_mm, Style::line("#37474f", 1.6));
  tp.legend({{closed_loop.runs.empty() ? "first run" : closed_loop.runs.front().label,
              Style::line("#37474f", 2)},
             {"max over " + std::to_string(closed_loop.runs.size()) + " runs",
              Style::line(kLimitColour, 2).dashed("6 3")}},
            "above");
}

}  // namespace

svg::Plot mapPlot(svg::Document& doc, const svg::Rect& area, const Map& map) {
  const double margin =
      0.02 * std::max(map.bounds_max(0) - map.bounds_min(0), map.bounds_max(1) - map.bounds_min(1));
  return Plot(doc, area, {map.bounds_min(0) - margin, map.bounds_max(0) + margin},
              {map.bounds_min(1) - margin, map.bounds_max(1) + margin}, true);
}

void drawMap(svg::Plot& plot, const Map& map) {
  plot.rect(map.bounds_min(0), map.bounds_min(1), map.bounds_max(0), map.bounds_max(1),
            Style::filled("#fbfbf8", "#333", 2));
  if (map.grid) report_grid::drawGrid(plot, *map.grid);  // beneath everything else
  const Style obstacle = Style::filled(kObstacleFill, kObstacleStroke, 1.2);
  for (const CircleObstacle& c : map.circles)
    plot.circle(c.center(0), c.center(1), c.radius, obstacle);
  for (const BoxObstacle& b : map.boxes)
    plot.rect(b.min(0), b.min(1), b.max(0), b.max(1), obstacle);
  for (const PolygonObstacle& p : map.polygons) {
    std::vector<svg::Point> points;
    for (const auto& v : p.vertices) points.push_back({v(0), v(1)});
    plot.polygon(points, obstacle);
  }
  const double radius = map.vehicle ? map.vehicle->params().footprint_radius : 0.2;
  // Keep-in regions: the map's and each segment's, outlined.
  auto keepIn = [&](const std::vector<PolygonObstacle>& polygons) {
    for (const PolygonObstacle& p : polygons) {
      std::vector<svg::Point> points;
      for (const auto& v : p.vertices) points.push_back({v(0), v(1)});
      plot.polygon(points, Style::line(kKeepInColour, 1.4).dashed("8 4"));
    }
  };
  keepIn(map.keep_in);
  for (const MapWaypoint& w : map.waypoints) keepIn(w.keep_in);
  keepIn(map.goal.keep_in);
  // Waypoints: the position tolerance, the heading when set (with its tolerance as a wedge), a
  // square for a stop.
  for (std::size_t k = 0; k < map.waypoints.size(); ++k) {
    const MapWaypoint& w = map.waypoints[k];
    plot.circle(w.x, w.y, std::max(w.position_tolerance, 0.02),
                Style::filled(kWaypointColour, kWaypointColour, 1).withOpacity(0.35),
                fmt::format("waypoint {}: ({:.2f}, {:.2f}), tolerance {:.2f} m{}{}", k + 1, w.x,
                            w.y, w.position_tolerance,
                            w.theta ? fmt::format(", theta {:.2f} \u00b1 {:.2f} rad", *w.theta,
                                                  w.theta_tolerance)
                                    : "",
                            w.stop ? ", stop" : ""));
    if (w.stop) {
      const double half = 0.5 * std::max(w.position_tolerance, 0.02);
      plot.rect(w.x - half, w.y - half, w.x + half, w.y + half, Style::line(kWaypointColour, 1.6));
    }
    if (w.theta) {
      const double arrow = 1.6 * radius;
      for (double side : {-1.0, 1.0})
        plot.doc().line(plot.px(w.x), plot.py(w.y),
                        plot.px(w.x + arrow * std::cos(*w.theta + side * w.theta_tolerance)),
                        plot.py(w.y + arrow * std::sin(*w.theta + side * w.theta_tolerance)),
                        Style::line(kWaypointColour, 1).dashed("3 2"));
      plot.doc().line(plot.px(w.x), plot.py(w.y), plot.px(w.x + arrow * std::cos(*w.theta)),
                      plot.py(w.y + arrow * std::sin(*w.theta)), Style::line(kWaypointColour, 2));
    }
  }
  // Goal: the position tolerance, the heading, the footprint there.
  plot.circle(map.goal.x, map.goal.y, radius, Style::line("#2e7d32", 1.2).dashed("4 3"));
  plot.circle(map.goal.x, map.goal.y, std::max(map.goal.position_tolerance, 0.02),
              Style::filled("#2e7d32", "#1b5e20", 1).withOpacity(0.5), "goal");
  const double arrow = 1.6 * radius;
  plot.doc().line(plot.px(map.goal.x), plot.py(map.goal.y),
                  plot.px(map.goal.x + arrow * std::cos(map.goal.theta)),
                  plot.py(map.goal.y + arrow * std::sin(map.goal.theta)),
                  Style::line("#1b5e20", 2));
  // Start: footprint and heading.
  plot.circle(map.start.x, map.start.y, radius,
              Style::filled("#1565c0", "#0d47a1", 1.5).withOpacity(0.35), "start");
  plot.doc().line(plot.px(map.start.x), plot.py(map.start.y),
                  plot.px(map.start.x + arrow * std::cos(map.start.theta)),
                  plot.py(map.start.y + arrow * std::sin(map.start.theta)),
                  Style::line("#0d47a1", 2));
}

void drawMapLabels(svg::Plot& plot, const Map& map, const std::vector<double>& passage_times) {
  const double radius = map.vehicle ? map.vehicle->params().footprint_radius : 0.2;
  TextStyle label;
  label.size = 12;
  label.bold = true;
  label.anchor = "middle";
  label.halo = true;
  label.fill = "#0d47a1";
  plot.doc().text(plot.px(map.start.x), plot.py(map.start.y) - radius * plot.scaleY() - 6, "start",
                  label);
  label.fill = "#1b5e20";
  plot.doc().text(plot.px(map.goal.x), plot.py(map.goal.y) - radius * plot.scaleY() - 6, "goal",
                  label);
  label.size = 11;
  label.bold = true;
  label.anchor = "middle";
  label.halo = true;
  label.fill = kWaypointColour;
  for (std::size_t k = 0; k < map.waypoints.size(); ++k) {
    const MapWaypoint& w = map.waypoints[k];
    std::string text = "W" + std::to_string(k + 1);
    if (k < passage_times.size()) text += fmt::format(" t = {:.2f} s", passage_times[k]);
    plot.doc().text(plot.px(w.x),
                    plot.py(w.y) + std::max(w.position_tolerance, 0.02) * plot.scaleY() + 13, text,
                    label);
  }
}

namespace {

// The route candidates, one row each, the chosen one in bold (docs/planning.md §1.2). Each cell
// is cut to its column, the last one to the page's right edge at `right`.
void drawCandidateTable(svg::Document& doc, double x, double y, double right,
                        const std::vector<ReportCandidate>& candidates, const TextStyle& style) {
  if (candidates.empty()) return;
  TextStyle head = style;
  head.bold = true;
  // The signature column holds six entries such as "+1@123" (longer ones are shown hashed).
  const double columns[] = {0, 34, 104, 420, 500, 590, 680};
  const char* titles[] = {"#",       "seed",   "homotopy signature", "search", "kinodyn.",
                          "refined", "outcome"};
  auto cell = [&](int k, double at, const std::string& text, const TextStyle& s) {
    const double width = (k < 6 ? x + columns[k + 1] - 4 : right) - (x + columns[k]);
    doc.text(x + columns[k], at, svg::fitText(text, width, s.size, s.bold), s);
  };
  for (int k = 0; k < 7; ++k) cell(k, y, titles[k], head);
  for (const ReportCandidate& c : candidates) {
    y += 17;
    TextStyle row = c.chosen ? head : style;
    const std::string cells[] = {
        std::to_string(c.index) + (c.chosen ? "*" : ""),
        std::to_string(c.seed),
        c.signature.empty() ? "-" : c.signature,
        figure(c.search_time, 2, "s"),
        std::isfinite(c.kinodynamic_duration) ? figure(c.kinodynamic_duration, 3, "s") : "-",
        std::isfinite(c.refined_duration) ? figure(c.refined_duration, 3, "s") : "-",
        c.chosen ? c.outcome + " (chosen)" : c.outcome};
    for (int k = 0; k < 7; ++k) cell(k, y, cells[k], row);
  }
}

// The page: the map on the left, the time plots stacked on the right.
constexpr double kPageWidth = 1320;
constexpr double kMapLeft = 30, kMapWidth = 720, kPlotLeft = 860, kPlotWidth = 420;
constexpr double kTop = 86;
constexpr double kPlotHeight = 150, kPlotGap = 90;

// The figures along the replay that the map and the time plots show.
struct ReplayFigures {
  Series reactions, voltages, slip;
  std::vector<double> margin, speed, yaw_rate, xs, ys;
};

ReplayFigures replayFigures(const Vehicle& vehicle, const Replay& replay, double eps, double mu) {
  const std::size_t n = replay.t.size();
  ReplayFigures f;
  for (std::vector<double>* v : {&f.margin, &f.speed, &f.yaw_rate, &f.xs, &f.ys}) v->resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const Vec3 v = replay.states[j].tail<3>();
    const Vec3& u = replay.controls[j];
    const Vec3 reaction = reactions(vehicle, v, u);
    const Vec3 force = traction(vehicle, v, u);
    f.reactions.t.push_back(replay.t[j]);
    for (int i = 0; i < 3; ++i) {
      f.reactions.values[i].push_back(reaction(i));
      f.voltages.values[i].push_back(u(i));
      // Friction needed |F_i|/N_i; shown up to 3μ (it grows without bound as N_i → 0).
      f.slip.values[i].push_back(
          reaction(i) > 1e-9 ? std::min(std::abs(force(i)) / reaction(i), 3 * mu) : 3 * mu);
    }
    f.margin[j] = reaction.minCoeff() - eps;
    f.speed[j] = std::hypot(v(0), v(1));
    f.yaw_rate[j] = std::abs(v(2)) / vehicle.lambda();
    f.xs[j] = replay.states[j](0);
    f.ys[j] = replay.states[j](1);
  }
  f.voltages.t = f.slip.t = f.reactions.t;
  return f;
}

double mapHeight(const Map& map) {
  const double map_aspect =
      (map.bounds_max(1) - map.bounds_min(1)) / (map.bounds_max(0) - map.bounds_min(0));
  return std::clamp(kMapWidth * map_aspect, 240.0, 620.0);
}

// The taller of the two columns: the time plots, or the map with its key, rows and table.
double pageHeight(const Map& map, const ReportOptions& options, double map_height) {
  const int plots = (map.limits.friction.has_value() ? 4 : 3) + (options.closed_loop ? 1 : 0);
  const double right_height = kTop + 20 + plots * (kPlotHeight + kPlotGap);
  const double table_height =
      options.candidates.empty() ? 0 : 40 + 17 * static_cast<double>(options.candidates.size());
  const double left_height = kTop + map_height + 250 + table_height;
  return std::max(right_height, left_height);
}

void drawTitle(svg::Document& doc, const Map& map, const Trajectory& trajectory,
               const VerificationReport& verification) {
  TextStyle title;
  title.size = 20;
  title.bold = true;
  doc.text(kMapLeft, 32,
           map.name + " \u2014 " + trajectory.stage + " trajectory (" + trajectory.planner +
               ", seed " + std::to_string(trajectory.seed) + ")",
           title);
  TextStyle subtitle;
  subtitle.size = 13;
  subtitle.fill = "#444";
  std::string line2 =
      "duration " + figure(trajectory.duration(), 2, "s") + "   \u00b7   " +
      std::to_string(trajectory.t.size()) + " knots, " +
      (trajectory.control_interpolation == ControlInterpolation::ZeroOrderHold ? "zero-order hold"
                                                                               : "linear") +
      " controls   \u00b7   planning " + figure(trajectory.planning_time, 2, "s") +
      "   \u00b7   vehicle " + map.vehicle->params().name;
  doc.text(kMapLeft, 54, line2, subtitle);
  TextStyle verdict;
  verdict.size = 13;
  verdict.bold = true;
  verdict.fill = verification.passed ? "#2e7d32" : kLimitColour;
  doc.text(kMapLeft, 74,
           std::string("verification ") + (verification.passed ? "PASSED" : "FAILED") + ": " +
               std::to_string(verification.checks) + " checks every \u2264 " +
               figure(verification.resolution * 1e3, 2, "ms") + " of the replayed controls",
           verdict);
}

// The replay sample at time t: the first at or after it, or the last.
std::size_t replayIndexAt(const Replay& replay, double t) {
  return std::min<std::size_t>(
      replay.t.size() - 1,
      static_cast<std::size_t>(std::lower_bound(replay.t.begin(), replay.t.end(), t) -
                               replay.t.begin()));
}

// Footprints at equal time intervals, coloured by the reaction margin, each with its heading.
void drawFootprints(Plot& mp, const Map& map, const Trajectory& trajectory, const Replay& replay,
                    const ReplayFigures& f, const svg::Range& margin_range, int disks) {
  svg::Document& doc = mp.doc();
  const double radius = map.vehicle->params().footprint_radius;
  const double t0 = trajectory.t.front(), t1 = trajectory.t.back();
  for (int k = 0; k < disks; ++k) {
    const double t = t0 + (t1 - t0) * k / (disks - 1);
    const std::size_t j = replayIndexAt(replay, t);
    const PlanarState& s = replay.states[j];
    const std::string tip =
        fmt::format("t = {:.2f} s, min N_i \u2212 \u03b5 = {:.2f} N, speed {:.2f} m/s", replay.t[j],
                    f.margin[j], f.speed[j]);
    const std::string colour =
        svg::scaleColour((f.margin[j] - margin_range.lo) / margin_range.span());
    mp.circle(s(0), s(1), radius, Style::filled(colour, "#37474f", 0.8).withOpacity(0.8), tip);
    doc.line(mp.px(s(0)), mp.py(s(1)), mp.px(s(0) + radius * std::cos(s(2))),
             mp.py(s(1) + radius * std::sin(s(2))), Style::line("#263238", 1.2));
    // Where the segment has a heading rule, the heading it asks for, longer and in its colour.
    const HeadingRule& rule = segmentHeading(map, segmentAt(trajectory, replay.t[j]));
    double wanted = 0;
    if (rule.kind != HeadingRuleKind::kFree &&
        wantedHeading(rule, s.head<3>(), s.tail<3>(), wanted))
      doc.line(mp.px(s(0)), mp.py(s(1)), mp.px(s(0) + 1.8 * radius * std::cos(wanted)),
               mp.py(s(1) + 1.8 * radius * std::sin(wanted)),
               Style::line(kRuleColour, 1.6).dashed("4 2"));
  }
}

// The path, where the reactions come closest to the limit, and where checks fail.
void drawPathMarks(Plot& mp, const Replay& replay, const ReplayFigures& f,
                   const VerificationReport& verification) {
  mp.line(f.xs, f.ys, Style::line("#212121", 1.6));
  const std::size_t worst = static_cast<std::size_t>(
      std::min_element(f.margin.begin(), f.margin.end()) - f.margin.begin());
  mp.marker(f.xs[worst], f.ys[worst], 5, Style::filled("white", kLimitColour, 2),
            fmt::format("min N_i \u2212 \u03b5 = {:.3f} N at t = {:.3f} s", f.margin[worst],
                        replay.t[worst]));
  for (const Violation& v : verification.violations) {
    const std::size_t j = replayIndexAt(replay, v.t);
    const double cx = mp.px(f.xs[j]), cy = mp.py(f.ys[j]);
    mp.doc().line(cx - 6, cy - 6, cx + 6, cy + 6, Style::line(kLimitColour, 2.5));
    mp.doc().line(cx - 6, cy + 6, cx + 6, cy - 6, Style::line(kLimitColour, 2.5));
  }
}

TextStyle smallStyle() {
  TextStyle small;
  small.size = 11;
  small.fill = "#555";
  return small;
}

TextStyle keyStyle() {
  TextStyle key = smallStyle();
  key.fill = "#222";
  return key;
}

// Under the map: the colour bar, the markers' key and what the footprints show.
void drawMapKey(svg::Document& doc, const svg::Rect& frame, double below,
                const svg::Range& margin_range, double radius, double footprint_interval) {
  colourBar(doc, {frame.x, below, 300, 12}, margin_range,
            "footprint colour: min\u1d62 N\u1d62 \u2212 \u03b5 [N]");
  const TextStyle key = keyStyle();
  doc.circle(frame.x + 336, below + 6, 5, Style::filled("white", kLimitColour, 2));
  doc.text(frame.x + 346, below + 10, "closest to tipping", key);
  TextStyle cross = key;
  cross.fill = kLimitColour;
  cross.bold = true;
  doc.text(frame.x + 466, below + 10, "\u2715", cross);
  doc.text(frame.x + 480, below + 10, "violation", key);
  doc.text(frame.x, below + 44,
           "footprint (radius " + figure(radius, 2, "m") + ") every " +
               figure(footprint_interval, 2, "s") +
               ", with its heading; path and curves from the replay of the controls",
           smallStyle());
}

struct VerificationRow {
  std::string name, value;
  bool ok;
};

std::vector<VerificationRow> verificationRows(const Map& map,
                                              const VerificationReport& verification) {
  const double eps = map.limits.reaction_margin;
  const double u_max = map.limits.voltage;
  std::vector<VerificationRow> rows = {
      {"min N\u1d62 \u2212 \u03b5",
       figure(verification.min_reaction_margin, 3, "N") +
           " at t = " + figure(verification.min_reaction_margin_time, 2, "s") +
           "   (\u03b5 = " + figure(eps, 2, "N") + ")",
       verification.min_reaction_margin >= -verification.options.reaction_tolerance},
      {"max |U\u1d62|",
       figure(verification.max_voltage, 2, "V") + "   (limit " + figure(u_max, 1, "V") + ")",
       verification.max_voltage <= u_max + verification.options.voltage_tolerance},
      {"min clearance",
       figure(verification.min_clearance, 3, "m") +
           " at t = " + figure(verification.min_clearance_time, 2, "s"),
       verification.min_clearance >= -verification.options.clearance_tolerance}};
  if (map.limits.friction.has_value())
    rows.push_back({"min \u03bcN\u1d62 \u2212 |F\u1d62|",
                    figure(verification.min_friction_margin, 3, "N") +
                        " at t = " + figure(verification.min_friction_margin_time, 2, "s") +
                        "   (\u03bc = " + figure(map.limits.friction.value_or(0), 2, "") + ")",
                    verification.min_friction_margin >= -verification.options.friction_tolerance});
  rows.push_back({"goal",
                  figure(verification.goal_position_error, 3, "m") + ", " +
                      figure(verification.goal_theta_error, 3, "rad") + " off; final " +
                      figure(verification.final_speed, 3, "m/s") + ", " +
                      figure(verification.final_yaw_rate, 3, "rad/s"),
                  verification.goal_reached});
  rows.push_back(
      {"replay vs stored",
       figure(verification.max_state_deviation, 4, "") + " (largest state difference at a knot)",
       verification.max_state_deviation <= verification.options.state_deviation_tolerance});
  return rows;
}

// The rows, a tick or a cross each, then the worst violations; returns the y after the rows.
double drawVerification(svg::Document& doc, double x, double y,
                        const VerificationReport& verification,
                        const std::vector<VerificationRow>& rows, const TextStyle& key) {
  for (const VerificationRow& r : rows) {
    TextStyle mark = key;
    mark.bold = true;
    mark.fill = r.ok ? "#2e7d32" : kLimitColour;
    doc.text(x, y, r.ok ? "\u2713" : "\u2717", mark);
    TextStyle name = key;
    name.bold = true;
    doc.text(x + 18, y, r.name, name);
    doc.text(x + 160, y, r.value, key);
    y += 17;
  }
  if (!verification.violations.empty()) {
    std::string worst_list = "worst: ";
    for (std::size_t k = 0; k < std::min<std::size_t>(3, verification.violations.size()); ++k) {
      const Violation& v = verification.violations[k];
      worst_list += std::string(k ? "; " : "") + violationName(v.what) +
                    fmt::format(" by {:.3f} at {:.2f} s", v.amount, v.t);
    }
    TextStyle bad = key;
    bad.fill = kLimitColour;
    doc.text(x, y + 4, worst_list, bad);
  }
  return y;
}

void drawReactionPlot(svg::Document& doc, const svg::Rect& frame, const svg::Range& time,
                      const Series& reactions, double eps, const ClosedLoopReport* closed_loop,
                      const VerificationReport& verification) {
  svg::Range n_range = svg::rangeOf({reactions.values[0], reactions.values[1], reactions.values[2]})
                           .including(0)
                           .including(eps);
  if (closed_loop)
    for (std::size_t j = 0; j < closed_loop->band.t.size(); ++j)
      n_range = n_range.including(closed_loop->band.low[j].minCoeff())
                    .including(closed_loop->band.high[j].maxCoeff());
  Plot np(doc, frame, time, n_range.padded(0.06));
  np.axes("t [s]", "N\u1d62 [N]",
          closed_loop ? "Normal reactions N\u1d62, band over " +
                            std::to_string(closed_loop->runs.size()) + " closed-loop runs"
                      : "Normal reactions N\u2081, N\u2082, N\u2083");
  drawViolationBands(np, verification);
  if (closed_loop) drawReactionBand(np, closed_loop->band);
  wheelLines(np, reactions);
  np.horizontal(0, Style::line("#888", 1));
  np.horizontal(eps, Style::line(kLimitColour, 1.4).dashed(), "\u03b5 = " + figure(eps, 2, "N"));
  np.legend(wheelLegend("N"), "above");
}

void drawVoltagePlot(svg::Document& doc, const svg::Rect& frame, const svg::Range& time,
                     const Series& voltages, double u_max, const VerificationReport& verification) {
  Plot up(doc, frame, time, svg::Range{-u_max, u_max}.padded(0.12));
  up.axes("t [s]", "U\u1d62 [V]", "Motor voltages U\u2081, U\u2082, U\u2083");
  drawViolationBands(up, verification);
  wheelLines(up, voltages);
  up.horizontal(u_max, Style::line(kLimitColour, 1.4).dashed(),
                "+U_max = " + figure(u_max, 0, "V"));
  up.horizontal(-u_max, Style::line(kLimitColour, 1.4).dashed(), "\u2212U_max");
  up.legend(wheelLegend("U"), "above");
}

void drawFrictionPlot(svg::Document& doc, const svg::Rect& frame, const svg::Range& time,
                      const Series& slip, double mu, const VerificationReport& verification) {
  Plot fp(doc, frame, time, svg::Range{0, 3 * mu}.padded(0.04));
  fp.axes("t [s]", "|F\u1d62| / N\u1d62", "Friction needed |F\u1d62|/N\u1d62 against \u03bc");
  drawViolationBands(fp, verification);
  wheelLines(fp, slip);
  fp.horizontal(mu, Style::line(kLimitColour, 1.4).dashed(), "\u03bc = " + figure(mu, 2, ""));
  fp.legend(wheelLegend(""), "above");
}

void drawSpeedPlot(svg::Document& doc, const svg::Rect& frame, const svg::Range& time,
                   const ReplayFigures& f, const MotionLimits& caps,
                   const std::vector<double>& waypoint_times,
                   const VerificationReport& verification) {
  svg::Range speed_range = svg::rangeOf({f.speed, f.yaw_rate}).including(0);
  if (caps.max_speed) speed_range = speed_range.including(*caps.max_speed);
  if (caps.max_yaw_rate) speed_range = speed_range.including(*caps.max_yaw_rate);
  Plot sp(doc, frame, time, {0, speed_range.hi > 0 ? speed_range.hi * 1.08 : 1});
  sp.axes("t [s]", "m/s, rad/s", "Speed |(v\u2081, v\u2082)| and yaw rate |\u03b8\u0307|");
  drawViolationBands(sp, verification);
  sp.line(f.reactions.t, f.speed, Style::line("#37474f", 1.6));
  sp.line(f.reactions.t, f.yaw_rate, Style::line("#8e24aa", 1.3).dashed("6 3"));
  if (caps.max_speed)
    sp.horizontal(*caps.max_speed, Style::line(kLimitColour, 1.4).dashed(),
                  "max_speed = " + figure(*caps.max_speed, 2, "m/s"));
  if (caps.max_yaw_rate)
    sp.horizontal(*caps.max_yaw_rate, Style::line("#8e24aa", 1.2).dashed("2 2"),
                  "max_yaw_rate = " + figure(*caps.max_yaw_rate, 2, "rad/s"));
  for (double t : waypoint_times) sp.vertical(t, Style::line(kWaypointColour, 1).dashed("2 3"));
  sp.legend({{"speed [m/s]", Style::line("#37474f", 2)},
             {"yaw rate [rad/s]", Style::line("#8e24aa", 2).dashed("6 3")}},
            "above");
}

// The time plots, stacked down the right column.
void drawTimePlots(svg::Document& doc, const Map& map, const Trajectory& trajectory,
                   const VerificationReport& verification, const ReplayFigures& f,
                   const ClosedLoopReport* closed_loop) {
  const svg::Range time{trajectory.t.front(), trajectory.t.back()};
  double plot_top = kTop + 30;
  auto nextFrame = [&]() {
    const svg::Rect r{kPlotLeft, plot_top, kPlotWidth, kPlotHeight};
    plot_top += kPlotHeight + kPlotGap;
    return r;
  };
  drawReactionPlot(doc, nextFrame(), time, f.reactions, map.limits.reaction_margin, closed_loop,
                   verification);
  drawVoltagePlot(doc, nextFrame(), time, f.voltages, map.limits.voltage, verification);
  if (map.limits.friction.has_value())
    drawFrictionPlot(doc, nextFrame(), time, f.slip, map.limits.friction.value_or(0), verification);
  if (closed_loop) drawTrackingPlot(doc, nextFrame(), time, *closed_loop);
  drawSpeedPlot(doc, nextFrame(), time, f, map.limits.motion, trajectory.waypoint_times,
                verification);
}

}  // namespace

std::string trajectoryReportSvg(const Map& map, const Trajectory& trajectory,
                                const VerificationReport& verification,
                                const ReportOptions& options) {
  const Vehicle& vehicle = *map.vehicle;
  const Replay replay = replayTrajectory(vehicle, trajectory, options.replay_resolution);
  const ReplayFigures figures =
      replayFigures(vehicle, replay, map.limits.reaction_margin, map.limits.friction.value_or(0));
  const double map_height = mapHeight(map);
  svg::Document doc(kPageWidth, pageHeight(map, options, map_height));
  drawTitle(doc, map, trajectory, verification);

  Plot mp = mapPlot(doc, {kMapLeft + 40, kTop, kMapWidth - 40, map_height}, map);
  mp.axes("x [m]", "y [m]", "", false);
  drawMap(mp, map);
  svg::Range margin_range = svg::rangeOf(figures.margin).including(0);
  if (!(margin_range.hi > margin_range.lo)) margin_range = margin_range.padded(0);
  // Footprints first so the path lies on top.
  const int disks = std::max(2, options.footprints);
  doc.beginClip(mp.frame());
  drawFootprints(mp, map, trajectory, replay, figures, margin_range, disks);
  drawPathMarks(mp, replay, figures, verification);
  drawMapLabels(mp, map, trajectory.waypoint_times);
  doc.endClip();

  // Colour bar, the verification figures and the candidates under the map.
  const double below = mp.frame().bottom() + 62;
  const double t0 = trajectory.t.front(), t1 = trajectory.t.back();
  drawMapKey(doc, mp.frame(), below, margin_range, vehicle.params().footprint_radius,
             (t1 - t0) / (disks - 1));
  const TextStyle key = keyStyle();
  const double y = drawVerification(doc, mp.frame().x, below + 68, verification,
                                    verificationRows(map, verification), key);
  drawCandidateTable(doc, mp.frame().x, y + 30, kPageWidth - 20, options.candidates, key);

  drawTimePlots(doc, map, trajectory, verification, figures, options.closed_loop);
  return doc.str();
}

void writeReport(const std::string& path, const Map& map, const Trajectory& trajectory,
                 const VerificationReport& verification, const ReportOptions& options) {
  writeFileAtomically(path, trajectoryReportSvg(map, trajectory, verification, options),
                      InputField::option("report_file"));
}

}  // namespace omniplan
