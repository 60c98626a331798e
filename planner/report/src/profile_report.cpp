#include "omniplan/report/profile_report.hpp"

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/report/svg.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace omniplan {

using nlohmann::json;

namespace {

constexpr const char* kWheelColors[3] = {"#1f77b4", "#d62728", "#2ca02c"};
constexpr const char* kLimitColor = "#777777";

json vec3Array(const std::vector<Vec3>& values) {
  json out = json::array();
  for (const Vec3& v : values) out.push_back({v(0), v(1), v(2)});
  return out;
}

std::string rowName(const CircleAnalysis& analysis, int k) {
  return k >= 0 && k < static_cast<int>(analysis.constraint_names.size())
             ? analysis.constraint_names[k]
             : std::string("none");
}

// ---- A small line-chart renderer (plain SVG text) ----

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::string color = "#1f77b4";
  bool dashed = false;
};

struct Rule {
  double value;
  std::string label;
  std::string color = kLimitColor;
};

struct Chart {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  std::vector<Rule> horizontal, vertical;
  std::vector<std::pair<double, double>> marks;  // crosses
};

std::string number(double value, int digits = 4) {
  if (!std::isfinite(value)) return value > 0 ? "inf" : (value < 0 ? "-inf" : "n/a");
  return fmt::format("{:.{}g}", value, digits);
}

// One panel with the shared plot helpers (svg.hpp); a non-finite value breaks a line.
void drawChart(svg::Document& doc, const Chart& chart, const svg::Rect& area) {
  std::vector<std::vector<double>> xs, ys;
  for (const Series& s : chart.series) xs.push_back(s.x), ys.push_back(s.y);
  svg::Range x = svg::rangeOf(xs), y = svg::rangeOf(ys);
  for (const Rule& r : chart.horizontal)
    if (std::isfinite(r.value)) y = y.including(r.value);
  for (const Rule& r : chart.vertical)
    if (std::isfinite(r.value)) x = x.including(r.value);
  const svg::Rect frame{area.x + 62, area.y + 46, area.width - 80, area.height - 92};
  svg::Plot plot(doc, frame, x, y.padded(0.05));
  plot.axes(chart.x_label, chart.y_label, chart.title);
  for (const Rule& r : chart.horizontal)
    if (std::isfinite(r.value))
      plot.horizontal(r.value, svg::Style::line(r.color, 1).dashed(), r.label);
  for (const Rule& r : chart.vertical)
    if (std::isfinite(r.value))
      plot.vertical(r.value, svg::Style::line(r.color, 1).dashed(), r.label);
  std::vector<svg::Plot::LegendEntry> legend;
  for (const Series& s : chart.series) {
    svg::Style style = svg::Style::line(s.color, 1.5);
    if (s.dashed) style = style.dashed("6 3");
    std::vector<double> run_x, run_y;
    auto flush = [&] {
      if (run_x.size() > 1) plot.line(run_x, run_y, style);
      run_x.clear(), run_y.clear();
    };
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        run_x.push_back(s.x[i]);
        run_y.push_back(s.y[i]);
      } else {
        flush();
      }
    }
    flush();
    if (!s.label.empty()) legend.push_back({s.label, style});
  }
  for (const auto& m : chart.marks)
    if (std::isfinite(m.first) && std::isfinite(m.second))
      plot.marker(m.first, m.second, 5, svg::Style::filled("black"), "becomes unsafe");
  if (!legend.empty()) plot.legend(legend, "above");
}

std::string renderPage(const std::string& title, const std::vector<std::string>& notes,
                       const std::vector<Chart>& charts) {
  const double chart_width = 480, chart_height = 320;
  const int columns = 2;
  const double header = 40 + 16 * notes.size();
  const int rows = static_cast<int>((charts.size() + columns - 1) / columns);
  svg::Document doc(columns * chart_width, header + rows * chart_height + 10);
  svg::TextStyle heading;
  heading.size = 16;
  heading.bold = true;
  doc.text(16, 26, title, heading);
  for (std::size_t i = 0; i < notes.size(); ++i) doc.text(16, 46 + 16 * i, notes[i]);
  for (std::size_t c = 0; c < charts.size(); ++c)
    drawChart(doc, charts[c],
              {(c % columns) * chart_width, header + (c / columns) * chart_height, chart_width,
               chart_height});
  return doc.str();
}

// N_i(t) with the ε line, and U_i(t) with ±U_max.
void addReactionAndVoltageCharts(std::vector<Chart>& charts, const std::string& what,
                                 const std::vector<double>& t, const std::vector<Vec3>& reactions,
                                 const std::vector<Vec3>& controls, const ProfileLimits& limits) {
  Chart n{"Normal reactions " + what, "t [s]", "N_i [N]", {}, {}, {}, {}};
  Chart u{"Voltages " + what, "t [s]", "U_i [V]", {}, {}, {}, {}};
  for (int i = 0; i < 3; ++i) {
    Series sn{"N" + std::to_string(i + 1), t, {}, kWheelColors[i], false};
    Series su{"U" + std::to_string(i + 1), t, {}, kWheelColors[i], false};
    for (std::size_t k = 0; k < t.size(); ++k) {
      sn.y.push_back(reactions[k](i));
      su.y.push_back(controls[k](i));
    }
    n.series.push_back(sn);
    u.series.push_back(su);
  }
  n.horizontal.push_back(
      {limits.reaction_margin, "eps = " + number(limits.reaction_margin) + " N"});
  if (std::isfinite(limits.voltage_limit)) {
    u.horizontal.push_back({limits.voltage_limit, "+Umax"});
    u.horizontal.push_back({-limits.voltage_limit, "-Umax"});
  }
  charts.push_back(n);
  charts.push_back(u);
}

Chart phasePlaneChart(const SpeedProfile& profile, const std::string& x_label) {
  Chart chart{"Phase plane: rate along the path", x_label, "rate ds/dt", {}, {}, {}, {}};
  chart.series.push_back({"maximum velocity curve", profile.s, profile.max_rate, "#ff7f0e", true});
  if (profile.controllable_rate != profile.rate)
    chart.series.push_back(
        {"controllable (can still stop)", profile.s, profile.controllable_rate, "#9467bd", true});
  chart.series.push_back({"time-optimal profile", profile.s, profile.rate, "#1f77b4", false});
  return chart;
}

std::string verificationNote(const ProfileVerification& v, const ProfileLimits& limits) {
  std::string note = std::string("replay (") + v.control +
                     ", 1 ms checks): " + (v.passed ? "PASSED" : "FAILED") +
                     "; min N - eps = " + number(v.min_reaction_margin) +
                     " N; max |U| = " + number(v.max_voltage, 6) + " V";
  if (std::isfinite(limits.voltage_limit)) note += " (limit " + number(limits.voltage_limit) + ")";
  if (v.min_friction_margin) note += "; min muN - |F| = " + number(*v.min_friction_margin) + " N";
  note += "; max position drift " + number(v.max_position_error, 3) + " m";
  return note;
}

}  // namespace

// ---- JSON ----

json finiteOrNull(double value) {
  return std::isfinite(value) ? json(value) : json(nullptr);
}

namespace {
json optionalOrNull(const std::optional<double>& value) {
  return value ? json(*value) : json(nullptr);
}
}  // namespace

json limitsToJson(const ProfileLimits& limits) {
  return {{"voltage", finiteOrNull(limits.voltage_limit)},
          {"reaction_margin", limits.reaction_margin},
          {"friction", limits.friction ? json(*limits.friction) : json(nullptr)},
          {"max_speed", optionalOrNull(limits.max_speed)},
          {"max_yaw_rate", optionalOrNull(limits.max_yaw_rate)},
          {"max_acceleration", optionalOrNull(limits.max_acceleration)},
          {"max_yaw_acceleration", optionalOrNull(limits.max_yaw_acceleration)}};
}

json speedProfileToJson(const SpeedProfile& profile) {
  return {{"t", profile.t},
          {"s", profile.s},
          {"rate", profile.rate},
          {"accel", profile.accel},
          {"poses", vec3Array(profile.poses)},
          {"controls", vec3Array(profile.controls)},
          {"reactions", vec3Array(profile.reactions)},
          {"max_rate", [&] {
             json out = json::array();
             for (double r : profile.max_rate) out.push_back(finiteOrNull(r));
             return out;
           }()}};
}

json verificationToJson(const ProfileVerification& v) {
  json out = {{"passed", v.passed},
              {"control", v.control},
              {"checks", v.checks},
              {"min_reaction_margin", v.min_reaction_margin},
              {"min_reaction_margin_time", v.min_reaction_margin_time},
              {"max_voltage", v.max_voltage},
              {"max_rate_error", v.max_rate_error},
              {"max_position_error", v.max_position_error},
              {"final_speed", v.final_speed}};
  out["min_friction_margin"] = optionalOrNull(v.min_friction_margin);
  out["max_speed"] = v.max_speed;
  out["max_yaw_rate"] = v.max_yaw_rate;
  out["max_acceleration"] = v.max_acceleration;
  out["max_yaw_acceleration"] = v.max_yaw_acceleration;
  out["motion_limits_held"] = v.motion_limits_held;
  return out;
}

json circleToJson(const CircleAnalysis& a, const ProfileVerification& speedup_check,
                  const LapProfile* laps, const ProfileVerification* lap_check) {
  const bool tangent = a.spec.heading == CircleHeading::Tangent;
  json j;
  j["radius"] = a.spec.radius;
  j["direction"] = a.spec.clockwise ? "cw" : "ccw";
  j["heading"] = tangent ? "tangent" : "fixed";
  if (!tangent) j["course_angle"] = a.spec.course_angle;
  j["limits"] = limitsToJson(a.limits);
  j["constraints"] = a.constraint_names;
  j["max_steady_rate"] = finiteOrNull(a.max_steady_rate);
  j["max_steady_speed"] = finiteOrNull(a.max_steady_rate * a.spec.radius);
  j["steady_binding"] = rowName(a, a.steady_binding);
  if (!tangent) j["steady_phase"] = a.steady_phase;
  j["max_rate"] = finiteOrNull(a.max_rate);
  j["accel_interval_at_rest"] = {finiteOrNull(a.accel_at_rest.lo),
                                 finiteOrNull(a.accel_at_rest.hi)};
  j["accel_interval_at_rest_binding"] = {rowName(a, a.accel_at_rest.lo_constraint),
                                         rowName(a, a.accel_at_rest.hi_constraint)};
  j["time_to_95"] = finiteOrNull(a.time_to_95);
  j["time_to_99"] = finiteOrNull(a.time_to_99);
  j["angle_to_99"] = finiteOrNull(a.angle_to_99);
  j["speedup_method"] = a.speedup_method;
  j["speedup_verification"] = verificationToJson(speedup_check);
  const UniformComparison& u = a.uniform;
  j["uniform"] = {{"accel", u.accel},
                  {"accel_rev_per_s2", u.accel / (2 * kPi)},
                  {"unsafe_time", finiteOrNull(u.unsafe_time)},
                  {"unsafe_rate", finiteOrNull(u.unsafe_rate)},
                  {"unsafe_phase", finiteOrNull(u.unsafe_phase)},
                  {"binding", rowName(a, u.binding)},
                  {"optimum_time", u.optimum_time ? json(*u.optimum_time) : json(nullptr)},
                  {"time_saved", u.optimum_time && std::isfinite(u.unsafe_time)
                                     ? json(u.unsafe_time - *u.optimum_time)
                                     : json(nullptr)}};
  json lo = json::array(), hi = json::array();
  for (const auto& row : a.intervals) {
    json lo_row = json::array(), hi_row = json::array();
    for (const AccelInterval& interval : row) {
      lo_row.push_back(interval.empty() ? json(nullptr) : finiteOrNull(interval.lo));
      hi_row.push_back(interval.empty() ? json(nullptr) : finiteOrNull(interval.hi));
    }
    lo.push_back(lo_row);
    hi.push_back(hi_row);
  }
  j["interval_table"] = {{"phases", a.phases}, {"rates", a.rates}, {"lo", lo}, {"hi", hi}};
  if (!tangent) {
    json steady = json::array(), mvc = json::array(), rest_lo = json::array(),
         rest_hi = json::array();
    for (std::size_t k = 0; k < a.steady_phases.size(); ++k) {
      steady.push_back(finiteOrNull(a.steady_by_phase[k]));
      mvc.push_back(finiteOrNull(a.max_rate_by_phase[k]));
      rest_lo.push_back(finiteOrNull(a.rest_by_phase[k].lo));
      rest_hi.push_back(finiteOrNull(a.rest_by_phase[k].hi));
    }
    j["phase_table"] = {{"phase", a.steady_phases},
                        {"max_steady_rate", steady},
                        {"max_rate", mvc},
                        {"rest_lo", rest_lo},
                        {"rest_hi", rest_hi}};
  }
  if (laps) {
    j["min_time"] = laps->min_time;
    j["method"] = laps->method;
    j["min_time_error_estimate"] =
        laps->min_time_error_estimate ? json(*laps->min_time_error_estimate) : json(nullptr);
    j["peak_rate"] = laps->peak_rate;
    j["cruise_time"] = laps->cruise_time;
    j["profile"] = speedProfileToJson(laps->profile);
  }
  if (lap_check) j["verification"] = verificationToJson(*lap_check);
  return j;
}

// ---- SVG ----

std::string circleReportSvg(const CircleAnalysis& a, const std::string& vehicle_name,
                            const LapProfile* laps, const ProfileVerification* verification) {
  const bool tangent = a.spec.heading == CircleHeading::Tangent;
  const std::string title =
      "Safe speed on a circle: " + vehicle_name + ", R = " + number(a.spec.radius) + " m, " +
      (a.spec.clockwise ? "cw" : "ccw") + ", " + (tangent ? "tangent heading" : "fixed heading");
  std::vector<std::string> notes;
  std::string limits = "limits: Umax = " + number(a.limits.voltage_limit) +
                       " V, eps = " + number(a.limits.reaction_margin) + " N, mu = " +
                       (a.limits.friction ? number(*a.limits.friction) : std::string("none"));
  notes.push_back(limits);
  notes.push_back("max steady orbit rate w* = " + number(a.max_steady_rate, 6) + " rad/s (" +
                  number(a.max_steady_rate * a.spec.radius, 5) + " m/s), bound by " +
                  rowName(a, a.steady_binding) + "; accel interval at rest [" +
                  number(a.accel_at_rest.lo, 5) + ", " + number(a.accel_at_rest.hi, 5) +
                  "] rad/s^2");
  notes.push_back("time-optimal speed-up from rest: 95% of w* at " + number(a.time_to_95, 5) +
                  " s, 99% at " + number(a.time_to_99, 5) + " s");
  const UniformComparison& u = a.uniform;
  notes.push_back("uniform " + number(u.accel / (2 * kPi)) + " rev/s^2 (paper): unsafe at t = " +
                  number(u.unsafe_time, 5) + " s (w = " + number(u.unsafe_rate, 5) + " rad/s, " +
                  rowName(a, u.binding) + "); the optimum reaches that rate at " +
                  (u.optimum_time ? number(*u.optimum_time, 5) + " s" : std::string("n/a")));
  if (laps)
    notes.push_back("minimum-time rest-to-rest profile: " + number(laps->min_time, 7) + " s (" +
                    laps->method + "), peak rate " + number(laps->peak_rate, 5) + " rad/s");
  if (verification) notes.push_back(verificationNote(*verification, a.limits));

  std::vector<Chart> charts;
  {
    Chart c{
        tangent ? "Admissible tangential acceleration" : "Acceleration admissible at every phase",
        "orbit rate w [rad/s]",
        "d(w)/dt [rad/s^2]",
        {},
        {},
        {},
        {}};
    Series lo{"lowest", a.rates, {}, "#d62728", false},
        hi{"highest", a.rates, {}, "#1f77b4", false};
    for (std::size_t r = 0; r < a.rates.size(); ++r) {
      double l = -std::numeric_limits<double>::infinity(), h = -l;
      for (const auto& row : a.intervals) l = std::max(l, row[r].lo), h = std::min(h, row[r].hi);
      const bool ok = l <= h;
      lo.y.push_back(ok ? l : NAN);
      hi.y.push_back(ok ? h : NAN);
    }
    c.series = {hi, lo};
    c.horizontal = {{0.0, "0"}, {u.accel, "uniform (paper)", "#2ca02c"}};
    c.vertical = {{a.max_steady_rate, "w*"}};
    charts.push_back(c);
  }
  {
    Chart c{"Speed-up from rest", "t [s]", "orbit rate w [rad/s]", {}, {}, {}, {}};
    c.series.push_back({"time-optimal", a.speedup.t, a.speedup.rate, "#1f77b4", false});
    Series uniform{"uniform (paper)", {}, {}, "#2ca02c", true};
    const double t_end = std::isfinite(u.unsafe_time) ? u.unsafe_time : 10.0;
    for (int i = 0; i <= 50; ++i) {
      uniform.x.push_back(t_end * i / 50);
      uniform.y.push_back(u.accel * t_end * i / 50);
    }
    c.series.push_back(uniform);
    c.horizontal = {{a.max_steady_rate, "w*"}};
    c.marks = {{u.unsafe_time, u.unsafe_rate}};
    charts.push_back(c);
  }
  if (!tangent) {
    Chart c{"Steady limits over the lap", "phase [deg]", "orbit rate [rad/s]", {}, {}, {}, {}};
    std::vector<double> degrees;
    for (double p : a.steady_phases) degrees.push_back(p * 180 / kPi);
    c.series.push_back({"max steady rate", degrees, a.steady_by_phase, "#1f77b4", false});
    c.series.push_back({"maximum velocity curve", degrees, a.max_rate_by_phase, "#ff7f0e", true});
    c.horizontal = {{a.max_steady_rate, "lap-wide w*"}};
    charts.push_back(c);
  }
  if (laps) {
    Chart phase = phasePlaneChart(laps->profile, "orbit angle s [rad]");
    charts.push_back(phase);
    addReactionAndVoltageCharts(charts, "(minimum-time laps)", laps->profile.t,
                                laps->profile.reactions, laps->profile.controls, a.limits);
  } else {
    addReactionAndVoltageCharts(charts, "(time-optimal speed-up)", a.speedup.t, a.speedup.reactions,
                                a.speedup.controls, a.limits);
  }
  return renderPage(title, notes, charts);
}

std::string pathProfileReportSvg(const std::string& title, const Path& path,
                                 const SpeedProfile& profile, const ProfileLimits& limits,
                                 const ProfileVerification& verification) {
  std::vector<std::string> notes;
  notes.push_back("limits: Umax = " + number(limits.voltage_limit) +
                  " V, eps = " + number(limits.reaction_margin) +
                  " N, mu = " + (limits.friction ? number(*limits.friction) : std::string("none")));
  notes.push_back("minimum time rest to rest: " + number(profile.duration(), 7) + " s over " +
                  std::to_string(path.size()) +
                  " samples (path length s = " + number(path.length(), 5) + ")");
  notes.push_back(verificationNote(verification, limits));
  std::vector<Chart> charts;
  {
    Chart c{"Path (x, y)", "x [m]", "y [m]", {}, {}, {}, {}};
    Series xy{"path", {}, {}, "#333333", false};
    for (const PathPoint& p : path.points()) {
      xy.x.push_back(p.pose(0));
      xy.y.push_back(p.pose(1));
    }
    c.series.push_back(xy);
    c.marks = {{xy.x.front(), xy.y.front()}};
    charts.push_back(c);
  }
  charts.push_back(phasePlaneChart(profile, "path parameter s"));
  addReactionAndVoltageCharts(charts, "(minimum-time profile)", profile.t, profile.reactions,
                              profile.controls, limits);
  return renderPage(title, notes, charts);
}

}  // namespace omniplan
