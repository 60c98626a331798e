#include "omniplan/core/verify.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "omniplan/constraints/no_slip_condition.hpp"
#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/constraints/voltage_box.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/simulate.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

namespace omniplan {

using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

double wrapAngle(double a) {  // to (−π, π]
  a = std::remainder(a, 2 * kPi);
  return a <= -kPi ? a + 2 * kPi : a;
}

// ∞-norm of a − b with the angle component wrapped.
double stateDistance(const PlanarState& a, const PlanarState& b) {
  PlanarState d = a - b;
  d(2) = wrapAngle(d(2));
  return d.cwiseAbs().maxCoeff();
}

// Groups consecutive failing samples of one check into episodes, each with its worst point.
class EpisodeTracker {
 public:
  EpisodeTracker(ViolationKind what, std::vector<Violation>& out) : what_(what), out_(&out) {}
  // `deficit` > tolerance fails (deficit = how far the constraint is violated, ≤ 0 when held).
  void sample(double t, double deficit, double tolerance) {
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
  void close() {
    if (open_) out_->push_back(current_);
    open_ = false;
  }

 private:
  ViolationKind what_;
  std::vector<Violation>* out_;
  bool open_ = false;
  Violation current_{0, ViolationKind::kReaction, 0};
};

json orNull(const std::optional<double>& x) {
  return x ? json(*x) : json(nullptr);
}

std::string fmt(double x, int precision = 4) {
  std::ostringstream out;
  out.precision(precision);
  out << x;
  return out.str();
}

}  // namespace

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
  const double t_end = tr.t.back();
  report.goal_position_error = std::hypot(end(0) - map.goal.x, end(1) - map.goal.y);
  report.goal_theta_error = std::abs(wrapAngle(end(2) - map.goal.theta));
  report.final_speed = std::hypot(end(3), end(4));
  report.final_yaw_rate = std::abs(end(5)) / map.vehicle->lambda();
  const double position_excess = report.goal_position_error - map.goal.position_tolerance;
  const double theta_excess = report.goal_theta_error - map.goal.theta_tolerance;
  const double speed_excess =
      map.goal.stop ? report.final_speed - options.stop_speed_tolerance : -kInf;
  const double yaw_rate_excess =
      map.goal.stop ? report.final_yaw_rate - options.stop_yaw_rate_tolerance : -kInf;
  if (position_excess > 0)
    episodes.push_back({t_end, ViolationKind::kGoalPosition, position_excess, t_end, t_end});
  if (theta_excess > 0)
    episodes.push_back({t_end, ViolationKind::kGoalTheta, theta_excess, t_end, t_end});
  if (speed_excess > 0)
    episodes.push_back({t_end, ViolationKind::kGoalSpeed, speed_excess, t_end, t_end});
  if (yaw_rate_excess > 0)
    episodes.push_back({t_end, ViolationKind::kGoalYawRate, yaw_rate_excess, t_end, t_end});
  report.goal_reached =
      position_excess <= 0 && theta_excess <= 0 && speed_excess <= 0 && yaw_rate_excess <= 0;
}

}  // namespace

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

  const ReactionCondition reaction(vehicle, map.limits.reaction_margin);
  const VoltageBox voltage(map.limits.voltage);
  const ClearanceCondition clearance = clearanceCondition(map);
  const NoSlipCondition no_slip(vehicle, report.friction);

  std::vector<Violation> episodes;
  EpisodeTracker reaction_track(ViolationKind::kReaction, episodes),
      voltage_track(ViolationKind::kVoltage, episodes),
      clearance_track(ViolationKind::kClearance, episodes),
      bounds_track(ViolationKind::kBounds, episodes),
      friction_track(ViolationKind::kFriction, episodes);

  report.min_reaction_margin = report.min_friction_margin = report.min_clearance = kInf;
  report.max_voltage = 0;
  for (std::size_t j = 0; j < replay.t.size(); ++j) {
    const double t = replay.t[j];
    const PlanarState& s = replay.states[j];
    const Vec3 v = s.tail<3>();
    const Vec3& U = replay.controls[j];
    if (j > 0) report.resolution = std::max(report.resolution, t - replay.t[j - 1]);

    const double n_margin = reaction.minValue(v, U);  // min_i N_i − ε
    if (n_margin < report.min_reaction_margin) {
      report.min_reaction_margin = n_margin;
      report.min_reaction_margin_time = t;
    }
    reaction_track.sample(t, -n_margin, options.reaction_tolerance);

    const double u_max = U.cwiseAbs().maxCoeff();
    if (u_max > report.max_voltage) {
      report.max_voltage = u_max;
      report.max_voltage_time = t;
    }
    voltage_track.sample(t, -voltage.minValue(U), options.voltage_tolerance);

    const Eigen::Vector2d p = s.head<2>();
    const double obstacles = clearance.obstacleValue(p).value;
    const double walls = clearance.boundsValue(p).value;
    if (std::min(obstacles, walls) < report.min_clearance) {
      report.min_clearance = std::min(obstacles, walls);
      report.min_clearance_time = t;
    }
    clearance_track.sample(t, -obstacles, options.clearance_tolerance);
    bounds_track.sample(t, -walls, options.clearance_tolerance);

    if (report.friction_checked) {
      const double f_margin = no_slip.minValue(v, U);  // min_i μN_i − |F_i|
      if (f_margin < report.min_friction_margin) {
        report.min_friction_margin = f_margin;
        report.min_friction_margin_time = t;
      }
      friction_track.sample(t, -f_margin, options.friction_tolerance);
    }
    ++report.checks;
  }
  for (EpisodeTracker* track :
       {&reaction_track, &voltage_track, &clearance_track, &bounds_track, &friction_track})
    track->close();
  if (!report.friction_checked) report.min_friction_margin = 0;

  // Replay vs the stored states at the knots.
  EpisodeTracker deviation_track(ViolationKind::kDeviation, episodes);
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

  report.violation_episodes = episodes.size();
  for (const Violation& e : episodes)
    if (!report.first_violation_time || e.t_start < *report.first_violation_time)
      report.first_violation_time = e.t_start;
  std::stable_sort(episodes.begin(), episodes.end(),
                   [](const Violation& a, const Violation& b) { return a.amount > b.amount; });
  if (episodes.size() > options.max_violations) episodes.resize(options.max_violations);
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
  }
  return "unknown";
}

json VerificationReport::toJson() const {
  json list = json::array();
  for (const Violation& v : violations)
    list.push_back({{"t", v.t},
                    {"what", violationName(v.what)},
                    {"amount", v.amount},
                    {"t_start", v.t_start},
                    {"t_end", v.t_end}});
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

std::string VerificationReport::summaryText() const {
  std::ostringstream out;
  out << "verification: " << (passed ? "passed" : "FAILED") << " (" << checks << " checks, every "
      << fmt(resolution * 1e3, 3) << " ms at most, over " << fmt(duration) << " s)\n";
  out << "  min N_i - eps     " << fmt(min_reaction_margin)
      << " N at t = " << fmt(min_reaction_margin_time) << " s (eps = " << fmt(reaction_margin)
      << " N)\n";
  if (friction_checked)
    out << "  min mu N_i - |F_i| " << fmt(min_friction_margin)
        << " N at t = " << fmt(min_friction_margin_time) << " s (mu = " << fmt(friction) << ")\n";
  out << "  max |U_i|         " << fmt(max_voltage) << " V at t = " << fmt(max_voltage_time)
      << " s (limit " << fmt(voltage_limit) << " V)\n";
  out << "  min clearance     " << fmt(min_clearance) << " m at t = " << fmt(min_clearance_time)
      << " s\n";
  out << "  goal              " << (goal_reached ? "reached" : "NOT reached") << ": position error "
      << fmt(goal_position_error) << " m, heading error " << fmt(goal_theta_error)
      << " rad, final speed " << fmt(final_speed) << " m/s, yaw rate " << fmt(final_yaw_rate)
      << " rad/s\n";
  out << "  replay vs stored  " << fmt(max_state_deviation) << " max at the knots\n";
  for (const Violation& v : violations)
    out << "  violation: " << violationName(v.what) << " by " << fmt(v.amount)
        << " at t = " << fmt(v.t) << " s (from " << fmt(v.t_start) << " to " << fmt(v.t_end)
        << " s)\n";
  if (violation_episodes > violations.size())
    out << "  ... " << violation_episodes - violations.size() << " more violations\n";
  return out.str();
}

}  // namespace omniplan
