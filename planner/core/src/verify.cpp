#include "omniplan/core/verify.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <limits>

#include "omniplan/constraints/motion_limits.hpp"
#include "omniplan/constraints/no_slip_condition.hpp"
#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/constraints/voltage_box.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/simulate.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"
#include "replay_extremes.hpp"
#include "verify_tasks.hpp"

namespace omniplan {

using nlohmann::json;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ∞-norm of a − b with the angle component wrapped.
double stateDistance(const PlanarState& a, const PlanarState& b) {
  PlanarState d = a - b;
  d(2) = wrapAngle(d(2));
  return d.cwiseAbs().maxCoeff();
}

json orNull(const std::optional<double>& x) {
  return x ? json(*x) : json(nullptr);
}

}  // namespace

void ViolationEpisodes::sample(double t, double deficit, double tolerance) {
  if (deficit > tolerance) {
    if (!open_) {
      open_ = true;
      current_ = Violation{t, what_, deficit, t, t};
    }
    current_.t_end = t;
    if (deficit > current_.amount) {
      current_.amount = deficit;
      current_.t = t;
    }
  } else {
    close();
  }
}

void ViolationEpisodes::close() {
  if (open_ && out_) out_->push_back(current_);
  open_ = false;
}

ReplayChecks::ReplayChecks(const Vehicle& vehicle, double reaction_margin, double voltage_limit,
                           std::optional<double> friction, const ClearanceCondition* clearance,
                           const VerificationOptions& options, std::vector<Violation>* episodes)
    : reaction_(vehicle, reaction_margin),
      voltage_(voltage_limit),
      clearance_(clearance),
      options_(options),
      reaction_track_(ViolationKind::kReaction, episodes),
      voltage_track_(ViolationKind::kVoltage, episodes),
      clearance_track_(ViolationKind::kClearance, episodes),
      bounds_track_(ViolationKind::kBounds, episodes),
      friction_track_(ViolationKind::kFriction, episodes) {
  if (friction) friction_.emplace(vehicle, *friction);
}

void ReplayChecks::sample(double t, const Eigen::Vector2d& position, const Vec3& v, const Vec3& U) {
  ReplayExtremes& e = extremes_;
  const double n_margin = reaction_.minValue(v, U);  // min_i N_i − ε
  if (n_margin < e.min_reaction_margin) {
    e.min_reaction_margin = n_margin;
    e.min_reaction_margin_time = t;
  }
  reaction_track_.sample(t, -n_margin, options_.reaction_tolerance);

  const double u_max = U.cwiseAbs().maxCoeff();
  if (u_max > e.max_voltage) {
    e.max_voltage = u_max;
    e.max_voltage_time = t;
  }
  voltage_track_.sample(t, -voltage_.minValue(U), options_.voltage_tolerance);

  if (clearance_) {
    const double obstacles = clearance_->obstacleValue(position).value;
    const double walls = clearance_->boundsValue(position).value;
    if (std::min(obstacles, walls) < e.min_clearance) {
      e.min_clearance = std::min(obstacles, walls);
      e.min_clearance_time = t;
    }
    clearance_track_.sample(t, -obstacles, options_.clearance_tolerance);
    bounds_track_.sample(t, -walls, options_.clearance_tolerance);
  }

  if (friction_) {
    const double f_margin = friction_->minValue(v, U);  // min_i μN_i − |F_i|
    if (f_margin < e.min_friction_margin) {
      e.min_friction_margin = f_margin;
      e.min_friction_margin_time = t;
    }
    friction_track_.sample(t, -f_margin, options_.friction_tolerance);
  }
  ++e.checks;
}

void ReplayChecks::close() {
  for (ViolationEpisodes* track :
       {&reaction_track_, &voltage_track_, &clearance_track_, &bounds_track_, &friction_track_})
    track->close();
}

bool ReplayChecks::dynamicsWithinTolerance() const {
  const ReplayExtremes& e = extremes_;
  return e.min_reaction_margin >= -options_.reaction_tolerance &&
         (!std::isfinite(voltage_.limit()) ||
          e.max_voltage <= voltage_.limit() + options_.voltage_tolerance) &&
         (!friction_ || e.min_friction_margin >= -options_.friction_tolerance);
}

Replay replayTrajectory(const Vehicle& vehicle, const Trajectory& tr, double resolution) {
  const std::size_t n = tr.t.size();
  if (n < 2) throw InputError("trajectory.t", "needs at least 2 times to replay");
  if (tr.states.size() != n || tr.controls.size() != n)
    throw InputError("trajectory", "states and controls must have one row per time");
  if (!(resolution > 0)) throw InputError("verification.resolution", "must be positive");
  const bool hold = tr.control_interpolation == ControlInterpolation::ZeroOrderHold;
  const ControlLaw law = tableControl(tr.t, tr.controls, hold);

  Replay replay;
  const auto expected = static_cast<std::size_t>(tr.duration() / resolution) + 2 * n;
  replay.t.reserve(expected);
  replay.states.reserve(expected);
  replay.controls.reserve(expected);
  SimState state = SimState::Zero();
  state.head<6>() = tr.states[0];
  replay.knot_states.push_back(tr.states[0]);
  SimulationOptions options;
  options.sample_interval = resolution;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double ta = tr.t[k], tb = tr.t[k + 1];
    options.t_end = tb;
    // Within (t_k, t_{k+1}) the table's law is smooth; simulate() reads it just before t_{k+1}
    // at the segment end, so a held row acts on the closed interval [t_k, t_{k+1}].
    const SimulationResult run = simulate(vehicle, state, ta, law, {}, options);
    for (std::size_t j = 0; j < run.t.size(); ++j) {
      const double s = std::clamp((run.t[j] - ta) / (tb - ta), 0.0, 1.0);
      replay.t.push_back(run.t[j]);
      replay.states.push_back(run.states[j].head<6>());
      replay.controls.push_back(hold ? tr.controls[k]
                                     : Vec3((1 - s) * tr.controls[k] + s * tr.controls[k + 1]));
    }
    state = run.states.back();
    replay.knot_states.push_back(state.head<6>());
  }
  return replay;
}

namespace {

// The start (the map's, with the map's vehicle) and the goal at the end of the replay (`end`).
void checkEnds(const Map& map, const Trajectory& tr, const PlanarState& end,
               const VerificationOptions& options, VerificationReport& report,
               std::vector<Violation>& episodes) {
  // The trajectory must start at the map's start, with the map's vehicle.
  PlanarState start;
  start << map.start.x, map.start.y, map.start.theta, map.start.v;
  const double start_error = stateDistance(tr.states[0], start);
  if (start_error > options.start_tolerance)
    episodes.push_back({tr.t[0], ViolationKind::kStart, start_error, tr.t[0], tr.t[0]});
  json traj_vehicle = vehicleParamsToJson(tr.vehicle),
       map_vehicle = vehicleParamsToJson(map.vehicle->params());
  traj_vehicle.erase("name");
  map_vehicle.erase("name");
  if (traj_vehicle != map_vehicle)
    episodes.push_back({tr.t[0], ViolationKind::kVehicle, 1, tr.t[0], tr.t[0]});

  // Goal at the end of the replay.
  const GoalCheck goal = checkGoal(map, end, map.vehicle->lambda(), tr.t.back(), options, episodes);
  report.goal_position_error = goal.position_error;
  report.goal_theta_error = goal.theta_error;
  report.final_speed = goal.final_speed;
  report.final_yaw_rate = goal.final_yaw_rate;
  report.goal_reached = goal.reached;
}

}  // namespace

GoalCheck checkGoal(const Map& map, const PlanarState& end, double lambda, double t_end,
                    const VerificationOptions& options, std::vector<Violation>& episodes) {
  GoalCheck goal;
  goal.position_error = std::hypot(end(0) - map.goal.x, end(1) - map.goal.y);
  goal.theta_error = std::abs(wrapAngle(end(2) - map.goal.theta));
  goal.final_speed = std::hypot(end(3), end(4));
  goal.final_yaw_rate = std::abs(end(5)) / lambda;
  const double position_excess = goal.position_error - map.goal.position_tolerance;
  const double theta_excess = goal.theta_error - map.goal.theta_tolerance;
  const double speed_excess =
      map.goal.stop ? goal.final_speed - options.stop_speed_tolerance : -kInf;
  const double yaw_rate_excess =
      map.goal.stop ? goal.final_yaw_rate - options.stop_yaw_rate_tolerance : -kInf;
  if (position_excess > 0)
    episodes.push_back({t_end, ViolationKind::kGoalPosition, position_excess, t_end, t_end});
  if (theta_excess > 0)
    episodes.push_back({t_end, ViolationKind::kGoalTheta, theta_excess, t_end, t_end});
  if (speed_excess > 0)
    episodes.push_back({t_end, ViolationKind::kGoalSpeed, speed_excess, t_end, t_end});
  if (yaw_rate_excess > 0)
    episodes.push_back({t_end, ViolationKind::kGoalYawRate, yaw_rate_excess, t_end, t_end});
  goal.reached =
      position_excess <= 0 && theta_excess <= 0 && speed_excess <= 0 && yaw_rate_excess <= 0;
  return goal;
}

VerificationReport verifyTrajectory(const Map& map, const Trajectory& tr,
                                    const VerificationOptions& options) {
  const Vehicle& vehicle = *map.vehicle;
  const Replay replay = replayTrajectory(vehicle, tr, options.resolution);

  VerificationReport report;
  report.options = options;
  report.reaction_margin = map.limits.reaction_margin;
  report.voltage_limit = map.limits.voltage;
  report.friction_checked = map.limits.friction.has_value();
  report.friction = map.limits.friction.value_or(0);
  report.duration = tr.duration();

  const ClearanceCondition clearance = clearanceCondition(map);
  std::vector<Violation> episodes;
  ReplayChecks checks(vehicle, map.limits.reaction_margin, map.limits.voltage, map.limits.friction,
                      &clearance, options, &episodes);
  for (std::size_t j = 0; j < replay.t.size(); ++j) {
    const double t = replay.t[j];
    const PlanarState& s = replay.states[j];
    if (j > 0) report.resolution = std::max(report.resolution, t - replay.t[j - 1]);
    checks.sample(t, s.head<2>(), s.tail<3>(), replay.controls[j]);
  }
  checks.close();
  const ReplayExtremes& extremes = checks.extremes();
  copyReplayExtremes(extremes, report);
  report.max_voltage_time = extremes.max_voltage_time;
  report.min_clearance_time = extremes.min_clearance_time;
  if (!report.friction_checked) report.min_friction_margin = 0;
  report.min_friction_margin_time = extremes.min_friction_margin_time;
  report.checks = extremes.checks;

  // Replay vs the stored states at the knots.
  ViolationEpisodes deviation_track(ViolationKind::kDeviation, &episodes);
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double d = stateDistance(replay.knot_states[k], tr.states[k]);
    if (d > report.max_state_deviation) {
      report.max_state_deviation = d;
      report.max_state_deviation_time = tr.t[k];
    }
    deviation_track.sample(tr.t[k], d, options.state_deviation_tolerance);
  }
  deviation_track.close();

  checkEnds(map, tr, replay.knot_states.back(), options, report, episodes);
  if (!isSingleMove(map)) checkTasks(map, tr, replay, options, report, episodes);

  report.violation_episodes = episodes.size();
  for (const Violation& e : episodes)
    if (!report.first_violation_time || e.t_start < *report.first_violation_time)
      report.first_violation_time = e.t_start;
  keepWorst(episodes, options.max_violations);
  report.violations = std::move(episodes);
  report.passed = report.violation_episodes == 0;
  return report;
}

const char* violationName(ViolationKind kind) {
  switch (kind) {
    case ViolationKind::kReaction:
      return "reaction";
    case ViolationKind::kClearance:
      return "clearance";
    case ViolationKind::kVoltage:
      return "voltage";
    case ViolationKind::kBounds:
      return "bounds";
    case ViolationKind::kFriction:
      return "friction";
    case ViolationKind::kGoalPosition:
      return "goal_position";
    case ViolationKind::kGoalTheta:
      return "goal_theta";
    case ViolationKind::kGoalSpeed:
      return "goal_speed";
    case ViolationKind::kGoalYawRate:
      return "goal_yaw_rate";
    case ViolationKind::kDeviation:
      return "deviation";
    case ViolationKind::kStart:
      return "start";
    case ViolationKind::kVehicle:
      return "vehicle";
    case ViolationKind::kSpeed:
      return "max_speed";
    case ViolationKind::kYawRate:
      return "max_yaw_rate";
    case ViolationKind::kAcceleration:
      return "max_acceleration";
    case ViolationKind::kYawAcceleration:
      return "max_yaw_acceleration";
    case ViolationKind::kHeading:
      return "heading";
    case ViolationKind::kKeepIn:
      return "keep_in";
    case ViolationKind::kWaypoint:
      return "waypoint";
    case ViolationKind::kWaypointOrder:
      return "waypoint_order";
    case ViolationKind::kWaypointTheta:
      return "waypoint_theta";
    case ViolationKind::kWaypointStop:
      return "waypoint_stop";
  }
  return "unknown";
}

json TaskFigures::toJson() const {
  json peaks = json::object();
  for (int k = 0; k < kMotionLimitKinds; ++k) {
    const std::string name = motionLimitName(static_cast<MotionLimitKind>(k));
    peaks["peak_" + name.substr(4)] = peak[k];  // peak_speed, peak_yaw_rate, ...
    peaks["peak_" + name.substr(4) + "_time"] = peak_time[k];
  }
  auto finite = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  peaks["waypoint_times"] = waypoint_times;
  peaks["max_waypoint_position_excess"] = finite(max_waypoint_position_excess);
  peaks["max_heading_excess"] = finite(max_heading_excess);
  peaks["max_heading_excess_time"] = max_heading_excess_time;
  peaks["min_keep_in_margin"] = finite(min_keep_in_margin);
  peaks["min_keep_in_margin_time"] = min_keep_in_margin_time;
  return peaks;
}

json violationsToJson(const std::vector<Violation>& violations) {
  json list = json::array();
  for (const Violation& v : violations)
    list.push_back({{"t", v.t},
                    {"what", violationName(v.what)},
                    {"amount", v.amount},
                    {"t_start", v.t_start},
                    {"t_end", v.t_end}});
  return list;
}

void keepWorst(std::vector<Violation>& episodes, std::size_t max) {
  std::stable_sort(episodes.begin(), episodes.end(),
                   [](const Violation& a, const Violation& b) { return a.amount > b.amount; });
  if (episodes.size() > max) episodes.resize(max);
}

json VerificationReport::singleMoveJson() const {
  const json list = violationsToJson(violations);
  return {{"passed", passed},
          {"min_reaction_margin", min_reaction_margin},
          {"min_reaction_margin_time", min_reaction_margin_time},
          {"min_friction_margin", friction_checked ? json(min_friction_margin) : json(nullptr)},
          {"min_friction_margin_time",
           friction_checked ? json(min_friction_margin_time) : json(nullptr)},
          {"max_voltage", max_voltage},
          {"max_voltage_time", max_voltage_time},
          {"min_clearance", min_clearance},
          {"min_clearance_time", min_clearance_time},
          {"goal_reached", goal_reached},
          {"goal_position_error", goal_position_error},
          {"goal_theta_error", goal_theta_error},
          {"final_speed", final_speed},
          {"final_yaw_rate", final_yaw_rate},
          {"max_state_deviation", max_state_deviation},
          {"max_state_deviation_time", max_state_deviation_time},
          {"checks", checks},
          {"resolution", resolution},
          {"duration", duration},
          {"reaction_margin", reaction_margin},
          {"voltage_limit", voltage_limit},
          {"friction", friction_checked ? json(friction) : json(nullptr)},
          {"first_violation_time", orNull(first_violation_time)},
          {"violation_episodes", violation_episodes},
          {"violations", list},
          {"tolerances",
           {{"reaction", options.reaction_tolerance},
            {"voltage", options.voltage_tolerance},
            {"clearance", options.clearance_tolerance},
            {"friction", options.friction_tolerance},
            {"stop_speed", options.stop_speed_tolerance},
            {"stop_yaw_rate", options.stop_yaw_rate_tolerance},
            {"state_deviation", options.state_deviation_tolerance},
            {"start", options.start_tolerance}}}};
}

json VerificationReport::toJson() const {
  json out = singleMoveJson();
  // Only for maps with tasks, so that a single move's figures are as before.
  if (tasks_checked) {
    out["tasks"] = tasks.toJson();
    out["tolerances"]["speed"] = options.speed_tolerance;
    out["tolerances"]["yaw_rate"] = options.yaw_rate_tolerance;
    out["tolerances"]["acceleration"] = options.acceleration_tolerance;
    out["tolerances"]["yaw_acceleration"] = options.yaw_acceleration_tolerance;
    out["tolerances"]["heading"] = options.heading_tolerance;
  }
  return out;
}

std::string VerificationReport::summaryText() const {
  std::string out =
      fmt::format("verification: {} ({} checks, every {:.3g} ms at most, over {:.4g} s)\n",
                  passed ? "passed" : "FAILED", checks, resolution * 1e3, duration);
  out += fmt::format("  min N_i - eps     {:.4g} N at t = {:.4g} s (eps = {:.4g} N)\n",
                     min_reaction_margin, min_reaction_margin_time, reaction_margin);
  if (friction_checked)
    out += fmt::format("  min mu N_i - |F_i| {:.4g} N at t = {:.4g} s (mu = {:.4g})\n",
                       min_friction_margin, min_friction_margin_time, friction);
  out += fmt::format("  max |U_i|         {:.4g} V at t = {:.4g} s (limit {:.4g} V)\n", max_voltage,
                     max_voltage_time, voltage_limit);
  out += fmt::format("  min clearance     {:.4g} m at t = {:.4g} s\n", min_clearance,
                     min_clearance_time);
  out += fmt::format(
      "  goal              {}: position error {:.4g} m, heading error {:.4g} rad, final speed "
      "{:.4g} m/s, yaw rate {:.4g} rad/s\n",
      goal_reached ? "reached" : "NOT reached", goal_position_error, goal_theta_error, final_speed,
      final_yaw_rate);
  out += fmt::format("  replay vs stored  {:.4g} max at the knots\n", max_state_deviation);
  if (tasks_checked) {
    out += fmt::format(
        "  tasks             peak speed {:.4g} m/s, yaw rate {:.4g} rad/s, acceleration {:.4g} "
        "m/s^2, yaw acceleration {:.4g} rad/s^2\n",
        tasks.peak[0], tasks.peak[1], tasks.peak[2], tasks.peak[3]);
    std::string times;
    for (double t : tasks.waypoint_times)
      times += fmt::format("{}{:.4g}", times.empty() ? "" : ", ", t);
    if (!tasks.waypoint_times.empty())
      out += fmt::format("  waypoints         passed at t = {} s\n", times);
  }
  for (const Violation& v : violations)
    out += fmt::format("  violation: {} by {:.4g} at t = {:.4g} s (from {:.4g} to {:.4g} s)\n",
                       violationName(v.what), v.amount, v.t, v.t_start, v.t_end);
  if (violation_episodes > violations.size())
    out += fmt::format("  ... {} more violations\n", violation_episodes - violations.size());
  return out;
}

}  // namespace omniplan
