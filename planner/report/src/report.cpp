#include "omniplan/report/report.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <sstream>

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

// The route candidates, one row each, the chosen one in bold (docs/planning.md §1.2).
void drawCandidateTable(svg::Document& doc, double x, double y,
                        const std::vector<ReportCandidate>& candidates, const TextStyle& style) {
  if (candidates.empty()) return;
  TextStyle head = style;
  head.bold = true;
  const double columns[] = {0, 30, 90, 250, 330, 420, 510};
  const char* titles[] = {"#",       "seed",   "homotopy signature", "search", "kinodyn.",
                          "refined", "outcome"};
  for (int k = 0; k < 7; ++k) doc.text(x + columns[k], y, titles[k], head);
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
    for (int k = 0; k < 7; ++k) doc.text(x + columns[k], y, cells[k], row);
  }
}

}  // namespace

std::string trajectoryReportSvg(const Map& map, const Trajectory& trajectory,
                                const VerificationReport& verification,
                                const ReportOptions& options) {
  const Vehicle& vehicle = *map.vehicle;
  const Replay replay = replayTrajectory(vehicle, trajectory, options.replay_resolution);
  const double eps = map.limits.reaction_margin;
  const double u_max = map.limits.voltage;
  const bool friction = map.limits.friction.has_value();
  const double mu = map.limits.friction.value_or(0);
  const double radius = vehicle.params().footprint_radius;

  // Figures along the replay.
  const std::size_t n = replay.t.size();
  Series N, U, slip;
  std::vector<double> margin(n), speed(n), yaw_rate(n), xs(n), ys(n);
  for (std::size_t j = 0; j < n; ++j) {
    const Vec3 v = replay.states[j].tail<3>();
    const Vec3& u = replay.controls[j];
    const Vec3 reaction = reactions(vehicle, v, u);
    const Vec3 force = traction(vehicle, v, u);
    N.t.push_back(replay.t[j]);
    for (int i = 0; i < 3; ++i) {
      N.values[i].push_back(reaction(i));
      U.values[i].push_back(u(i));
      // Friction needed |F_i|/N_i; shown up to 3μ (it grows without bound as N_i → 0).
      slip.values[i].push_back(
          reaction(i) > 1e-9 ? std::min(std::abs(force(i)) / reaction(i), 3 * mu) : 3 * mu);
    }
    margin[j] = reaction.minCoeff() - eps;
    speed[j] = std::hypot(v(0), v(1));
    yaw_rate[j] = std::abs(v(2)) / vehicle.lambda();
    xs[j] = replay.states[j](0);
    ys[j] = replay.states[j](1);
  }
  U.t = slip.t = N.t;
  const double t0 = trajectory.t.front(), t1 = trajectory.t.back();

  // ---- Layout ----
  const double width = 1320;
  const double map_left = 30, map_width = 720, plot_left = 860, plot_width = 420;
  const double top = 86;
  const double map_aspect =
      (map.bounds_max(1) - map.bounds_min(1)) / (map.bounds_max(0) - map.bounds_min(0));
  const double map_height = std::clamp(map_width * map_aspect, 240.0, 620.0);
  const ClosedLoopReport* closed_loop = options.closed_loop;
  const int plots = (friction ? 4 : 3) + (closed_loop ? 1 : 0);
  const double plot_height = 150, plot_gap = 90;
  const double right_height = top + 20 + plots * (plot_height + plot_gap);
  const double table_height =
      options.candidates.empty() ? 0 : 40 + 17 * static_cast<double>(options.candidates.size());
  const double left_height = top + map_height + 250 + table_height;
  svg::Document doc(width, std::max(right_height, left_height));

  // ---- Title ----
  TextStyle title;
  title.size = 20;
  title.bold = true;
  doc.text(map_left, 32,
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
      "   \u00b7   vehicle " + vehicle.params().name;
  doc.text(map_left, 54, line2, subtitle);
  TextStyle verdict;
  verdict.size = 13;
  verdict.bold = true;
  verdict.fill = verification.passed ? "#2e7d32" : kLimitColour;
  doc.text(map_left, 74,
           std::string("verification ") + (verification.passed ? "PASSED" : "FAILED") + ": " +
               std::to_string(verification.checks) + " checks every \u2264 " +
               figure(verification.resolution * 1e3, 2, "ms") + " of the replayed controls",
           verdict);

  // ---- Map with the path ----
  Plot mp = mapPlot(doc, {map_left + 40, top, map_width - 40, map_height}, map);
  mp.axes("x [m]", "y [m]", "", false);
  drawMap(mp, map);
  svg::Range margin_range = svg::rangeOf(margin).including(0);
  if (!(margin_range.hi > margin_range.lo)) margin_range = margin_range.padded(0);
  auto colourOf = [&](double m) {
    return svg::scaleColour((m - margin_range.lo) / margin_range.span());
  };
  // Footprints at equal time intervals, drawn first so the path lies on top.
  const int disks = std::max(2, options.footprints);
  doc.beginClip(mp.frame());
  for (int k = 0; k < disks; ++k) {
    const double t = t0 + (t1 - t0) * k / (disks - 1);
    const std::size_t j = std::min<std::size_t>(
        n - 1, static_cast<std::size_t>(std::lower_bound(replay.t.begin(), replay.t.end(), t) -
                                        replay.t.begin()));
    const PlanarState& s = replay.states[j];
    const std::string tip =
        fmt::format("t = {:.2f} s, min N_i \u2212 \u03b5 = {:.2f} N, speed {:.2f} m/s", replay.t[j],
                    margin[j], speed[j]);
    mp.circle(s(0), s(1), radius,
              Style::filled(colourOf(margin[j]), "#37474f", 0.8).withOpacity(0.8), tip);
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
  mp.line(xs, ys, Style::line("#212121", 1.6));
  // Where the reactions come closest to the limit, and where checks fail.
  const std::size_t worst =
      static_cast<std::size_t>(std::min_element(margin.begin(), margin.end()) - margin.begin());
  mp.marker(xs[worst], ys[worst], 5, Style::filled("white", kLimitColour, 2),
            fmt::format("min N_i \u2212 \u03b5 = {:.3f} N at t = {:.3f} s", margin[worst],
                        replay.t[worst]));
  for (const Violation& v : verification.violations) {
    const std::size_t j = std::min<std::size_t>(
        n - 1, static_cast<std::size_t>(std::lower_bound(replay.t.begin(), replay.t.end(), v.t) -
                                        replay.t.begin()));
    const double cx = mp.px(xs[j]), cy = mp.py(ys[j]);
    doc.line(cx - 6, cy - 6, cx + 6, cy + 6, Style::line(kLimitColour, 2.5));
    doc.line(cx - 6, cy + 6, cx + 6, cy - 6, Style::line(kLimitColour, 2.5));
  }
  drawMapLabels(mp, map, trajectory.waypoint_times);
  doc.endClip();
  TextStyle small;
  small.size = 11;
  small.fill = "#555";

  // Colour bar and the verification figures under the map.
  const double below = mp.frame().bottom() + 62;
  colourBar(doc, {mp.frame().x, below, 300, 12}, margin_range,
            "footprint colour: min\u1d62 N\u1d62 \u2212 \u03b5 [N]");
  TextStyle key = small;
  key.fill = "#222";
  doc.circle(mp.frame().x + 336, below + 6, 5, Style::filled("white", kLimitColour, 2));
  doc.text(mp.frame().x + 346, below + 10, "closest to tipping", key);
  TextStyle cross = key;
  cross.fill = kLimitColour;
  cross.bold = true;
  doc.text(mp.frame().x + 466, below + 10, "\u2715", cross);
  doc.text(mp.frame().x + 480, below + 10, "violation", key);
  doc.text(mp.frame().x, below + 44,
           "footprint (radius " + figure(radius, 2, "m") + ") every " +
               figure((t1 - t0) / (disks - 1), 2, "s") +
               ", with its heading; path and curves from the replay of the controls",
           small);

  struct Row {
    std::string name, value;
    bool ok;
  };
  std::vector<Row> rows = {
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
  if (friction)
    rows.push_back({"min \u03bcN\u1d62 \u2212 |F\u1d62|",
                    figure(verification.min_friction_margin, 3, "N") +
                        " at t = " + figure(verification.min_friction_margin_time, 2, "s") +
                        "   (\u03bc = " + figure(mu, 2, "") + ")",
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
  double y = below + 68;
  for (const Row& r : rows) {
    TextStyle mark = key;
    mark.bold = true;
    mark.fill = r.ok ? "#2e7d32" : kLimitColour;
    doc.text(mp.frame().x, y, r.ok ? "\u2713" : "\u2717", mark);
    TextStyle name = key;
    name.bold = true;
    doc.text(mp.frame().x + 18, y, r.name, name);
    doc.text(mp.frame().x + 160, y, r.value, key);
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
    doc.text(mp.frame().x, y + 4, worst_list, bad);
  }
  drawCandidateTable(doc, mp.frame().x, y + 30, options.candidates, key);

  // ---- Time plots ----
  const svg::Range time{t0, t1};
  double plot_top = top + 30;
  auto nextFrame = [&]() {
    const svg::Rect r{plot_left, plot_top, plot_width, plot_height};
    plot_top += plot_height + plot_gap;
    return r;
  };

  svg::Range n_range =
      svg::rangeOf({N.values[0], N.values[1], N.values[2]}).including(0).including(eps);
  if (closed_loop)
    for (std::size_t j = 0; j < closed_loop->band.t.size(); ++j)
      n_range = n_range.including(closed_loop->band.low[j].minCoeff())
                    .including(closed_loop->band.high[j].maxCoeff());
  Plot np(doc, nextFrame(), time, n_range.padded(0.06));
  np.axes("t [s]", "N\u1d62 [N]",
          closed_loop ? "Normal reactions N\u1d62, band over " +
                            std::to_string(closed_loop->runs.size()) + " closed-loop runs"
                      : "Normal reactions N\u2081, N\u2082, N\u2083");
  drawViolationBands(np, verification);
  if (closed_loop) drawReactionBand(np, closed_loop->band);
  wheelLines(np, N);
  np.horizontal(0, Style::line("#888", 1));
  np.horizontal(eps, Style::line(kLimitColour, 1.4).dashed(), "\u03b5 = " + figure(eps, 2, "N"));
  np.legend(wheelLegend("N"), "above");

  Plot up(doc, nextFrame(), time, svg::Range{-u_max, u_max}.padded(0.12));
  up.axes("t [s]", "U\u1d62 [V]", "Motor voltages U\u2081, U\u2082, U\u2083");
  drawViolationBands(up, verification);
  wheelLines(up, U);
  up.horizontal(u_max, Style::line(kLimitColour, 1.4).dashed(),
                "+U_max = " + figure(u_max, 0, "V"));
  up.horizontal(-u_max, Style::line(kLimitColour, 1.4).dashed(), "\u2212U_max");
  up.legend(wheelLegend("U"), "above");

  if (friction) {
    Plot fp(doc, nextFrame(), time, svg::Range{0, 3 * mu}.padded(0.04));
    fp.axes("t [s]", "|F\u1d62| / N\u1d62", "Friction needed |F\u1d62|/N\u1d62 against \u03bc");
    drawViolationBands(fp, verification);
    wheelLines(fp, slip);
    fp.horizontal(mu, Style::line(kLimitColour, 1.4).dashed(), "\u03bc = " + figure(mu, 2, ""));
    fp.legend(wheelLegend(""), "above");
  }

  if (closed_loop) drawTrackingPlot(doc, nextFrame(), time, *closed_loop);

  const MotionLimits& caps = map.limits.motion;
  svg::Range speed_range = svg::rangeOf({speed, yaw_rate}).including(0);
  if (caps.max_speed) speed_range = speed_range.including(*caps.max_speed);
  if (caps.max_yaw_rate) speed_range = speed_range.including(*caps.max_yaw_rate);
  Plot sp(doc, nextFrame(), time, {0, speed_range.hi > 0 ? speed_range.hi * 1.08 : 1});
  sp.axes("t [s]", "m/s, rad/s", "Speed |(v\u2081, v\u2082)| and yaw rate |\u03b8\u0307|");
  drawViolationBands(sp, verification);
  sp.line(N.t, speed, Style::line("#37474f", 1.6));
  sp.line(N.t, yaw_rate, Style::line("#8e24aa", 1.3).dashed("6 3"));
  if (caps.max_speed)
    sp.horizontal(*caps.max_speed, Style::line(kLimitColour, 1.4).dashed(),
                  "max_speed = " + figure(*caps.max_speed, 2, "m/s"));
  if (caps.max_yaw_rate)
    sp.horizontal(*caps.max_yaw_rate, Style::line("#8e24aa", 1.2).dashed("2 2"),
                  "max_yaw_rate = " + figure(*caps.max_yaw_rate, 2, "rad/s"));
  for (double t : trajectory.waypoint_times)
    sp.vertical(t, Style::line(kWaypointColour, 1).dashed("2 3"));
  sp.legend({{"speed [m/s]", Style::line("#37474f", 2)},
             {"yaw rate [rad/s]", Style::line("#8e24aa", 2).dashed("6 3")}},
            "above");
  return doc.str();
}

void writeReport(const std::string& path, const Map& map, const Trajectory& trajectory,
                 const VerificationReport& verification, const ReportOptions& options) {
  writeFileAtomically(path, trajectoryReportSvg(map, trajectory, verification, options),
                      InputField::option("report_file"));
}

}  // namespace omniplan
