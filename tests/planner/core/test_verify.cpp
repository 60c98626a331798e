// Dense verification: hand-made trajectories (stored states from an independent single simulate()
// run over the whole table) that violate one thing each are caught at the right time; a good one
// passes.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "omniplan/core/verify.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/simulate.hpp"

using namespace omniplan;

namespace {

Map openMap(double x_max = 20, double y_half = 10) {
  Map map;
  map.name = "test_open";
  map.vehicle = std::make_shared<const Vehicle>(paperSymmetricParams());
  map.bounds_min = Eigen::Vector2d(-1, -y_half);
  map.bounds_max = Eigen::Vector2d(x_max, y_half);
  map.limits.voltage = 40;
  map.limits.reaction_margin = 0;
  map.goal.x = 100;  // unreachable unless a test sets it
  return map;
}

Trajectory emptyTrajectory(const Map& map, ControlInterpolation interpolation) {
  Trajectory tr;
  tr.map = map.name;
  tr.vehicle = map.vehicle->params();
  tr.stage = interpolation == ControlInterpolation::Linear ? "refined" : "kinodynamic";
  tr.control_interpolation = interpolation;
  tr.reaction_margin = map.limits.reaction_margin;
  tr.voltage_limit = map.limits.voltage;
  return tr;
}

SimState mapStart(const Map& map) {
  SimState s = SimState::Zero();
  s.head<3>() << map.start.x, map.start.y, map.start.theta;
  s.segment<3>(3) = map.start.v;
  return s;
}

// Zero-order hold, knots every dt on [0, duration]; the control of each interval may depend on
// the state at its knot, so the stored states come from a simulate() run per interval.
Trajectory makeTrajectory(const Map& map, double duration, double dt,
                          const std::function<Vec3(double, const Vec3& v)>& control_at) {
  Trajectory tr = emptyTrajectory(map, ControlInterpolation::ZeroOrderHold);
  const int n = static_cast<int>(std::lround(duration / dt));
  SimState s = mapStart(map);
  for (int k = 0; k <= n; ++k) {
    tr.t.push_back(dt * k);
    tr.states.push_back(s.head<6>());
    tr.controls.push_back(control_at(dt * k, s.segment<3>(3)));
    tr.reactions.push_back(reactions(*map.vehicle, s.segment<3>(3), tr.controls.back()));
    if (k == n) break;
    SimulationOptions o;
    o.t_end = dt * (k + 1);
    o.sample_interval = dt;
    s = simulate(*map.vehicle, s, dt * k, constantControl(tr.controls.back()), {}, o).states.back();
  }
  return tr;
}

// Linear interpolation of a time-only control table; stored states from one simulate() run
// over the whole table (breakpoints at the knots, samples at the knots).
Trajectory makeLinearTrajectory(const Map& map, double duration, double dt,
                                const std::function<Vec3(double)>& control_at) {
  Trajectory tr = emptyTrajectory(map, ControlInterpolation::Linear);
  const int n = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k <= n; ++k) {
    tr.t.push_back(dt * k);
    tr.controls.push_back(control_at(dt * k));
  }
  SimulationOptions o;
  o.t_end = duration;
  o.sample_interval = dt;
  o.breakpoints = tr.t;
  const SimulationResult run =
      simulate(*map.vehicle, mapStart(map), 0, tableControl(tr.t, tr.controls, false), {}, o);
  REQUIRE(run.t.size() == tr.t.size());
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    tr.states.push_back(run.states[k].head<6>());
    tr.reactions.push_back(reactions(*map.vehicle, tr.states[k].tail<3>(), tr.controls[k]));
  }
  return tr;
}

// Straight run along x: accelerate at `a` for half the time, brake for the other half,
// voltages from inverse dynamics at each knot.
Trajectory straightRun(const Map& map, double a, double duration, double dt = 0.01) {
  const Vehicle& vehicle = *map.vehicle;
  return makeTrajectory(map, duration, dt, [&vehicle, a, duration](double t, const Vec3& v) {
    return inverseDynamics(vehicle, v, Vec3(t < duration / 2 - 1e-9 ? a : -a, 0, 0));
  });
}

const Violation* findViolation(const VerificationReport& r, ViolationKind what) {
  for (const Violation& v : r.violations)
    if (v.what == what) return &v;
  return nullptr;
}

}  // namespace

TEST_CASE("a gentle straight run that stops at the goal passes", "[verify]") {
  Map map = openMap();
  map.goal.x = 4;  // a (T/2)² with a = 1, T = 4
  const Trajectory tr = straightRun(map, 1.0, 4.0);
  const VerificationReport r = verifyTrajectory(map, tr);
  INFO(r.summaryText());
  REQUIRE(r.passed);
  REQUIRE(r.violations.empty());
  REQUIRE(r.goal_reached);
  REQUIRE(r.goal_position_error < 0.05);
  REQUIRE(r.final_speed < 0.01);
  REQUIRE(r.max_state_deviation < 1e-6);  // the same controls replayed the same way
  REQUIRE(r.checks >= 4000);              // ≥ one check per ms
  REQUIRE(r.resolution <= 1e-3 + 1e-12);
  REQUIRE(r.min_reaction_margin > 5);
  REQUIRE(r.max_voltage > 1);
  REQUIRE(r.min_clearance == Approx(0.8).margin(1e-6));  // wall x = −1 at the start, footprint 0.2
  const auto j = r.toJson();
  for (const char* key : {"passed", "min_reaction_margin", "max_voltage", "min_clearance",
                          "goal_reached", "goal_position_error", "goal_theta_error", "final_speed",
                          "checks", "resolution", "violations", "max_state_deviation"})
    REQUIRE(j.contains(key));
  REQUIRE(j["passed"] == true);
  REQUIRE(j["min_friction_margin"].is_null());
}

TEST_CASE("Example I voltages tip the vehicle: the reaction violation starts at 2.69 s",
          "[verify]") {
  Map map = openMap(100, 100);
  map.bounds_min(0) = -100;
  const Vec3 U(-20, 30, -12);
  const Trajectory tr = makeTrajectory(map, 3.5, 0.05, [U](double, const Vec3&) { return U; });
  VerificationOptions options;
  options.reaction_tolerance = 0;
  const VerificationReport r = verifyTrajectory(map, tr, options);
  REQUIRE(!r.passed);
  const Violation* v = findViolation(r, ViolationKind::kReaction);
  REQUIRE(v);
  // Spec §9: N3 first reaches 0 at t ≈ 2.69 s. Independently: simulate()'s event location.
  EventFunction lift{"N3", [&map](double, const SimState& s, const Vec3& u) {
                       return reactions(*map.vehicle, s.segment<3>(3), u)(2);
                     }};
  SimulationOptions o;
  o.t_end = 3.5;
  const SimulationResult run =
      simulate(*map.vehicle, SimState::Zero(), 0, constantControl(U), {lift}, o);
  REQUIRE(run.first_event_time[0]);
  const double t_lift = *run.first_event_time[0];
  CHECK(t_lift == Approx(2.69).margin(0.01));
  REQUIRE(v->t_start >= t_lift - 1e-6);
  REQUIRE(v->t_start <= t_lift + 1e-3 + 1e-9);  // the next check after the crossing
  REQUIRE(*r.first_violation_time == v->t_start);
  REQUIRE(r.min_reaction_margin < 0);
  REQUIRE(v->amount == Approx(-r.min_reaction_margin));
}

TEST_CASE("friction: the Example I wheel 3 slips before it lifts", "[verify]") {
  Map map = openMap(100, 100);
  map.bounds_min(0) = -100;
  const Vec3 U(-20, 30, -12);
  const Trajectory tr = makeTrajectory(map, 3.0, 0.05, [U](double, const Vec3&) { return U; });
  // Spec §4: wheel 3 needs μ ≈ 0.8 at t = 0 and μ ≈ 2 at t = 2 s.
  map.limits.friction = 0.7;
  VerificationReport r = verifyTrajectory(map, tr);
  const Violation* slip = findViolation(r, ViolationKind::kFriction);
  REQUIRE(slip);
  REQUIRE(slip->t_start == 0);
  map.limits.friction = 1.0;
  r = verifyTrajectory(map, tr);
  slip = findViolation(r, ViolationKind::kFriction);
  REQUIRE(slip);
  // Independently: where |F_3| / N_3 first exceeds 1 along a plain simulation.
  SimulationOptions o;
  o.t_end = 3.0;
  o.sample_interval = 1e-4;
  const SimulationResult run =
      simulate(*map.vehicle, SimState::Zero(), 0, constantControl(U), {}, o);
  double t_slip = -1;
  for (std::size_t j = 0; j < run.t.size() && t_slip < 0; ++j) {
    const Vec3 v = run.states[j].segment<3>(3);
    const Vec3 N = reactions(*map.vehicle, v, U), F = traction(*map.vehicle, v, U);
    if ((N - F.cwiseAbs()).minCoeff() < -0.01) t_slip = run.t[j];
  }
  REQUIRE(t_slip > 0);
  REQUIRE(t_slip < 2.69);
  REQUIRE(slip->t_start == Approx(t_slip).margin(1.01e-3));
  REQUIRE(r.friction_checked);
  REQUIRE(r.toJson()["min_friction_margin"].is_number());
}

TEST_CASE("an obstacle on the path is caught when the footprint touches it", "[verify]") {
  Map map = openMap();
  map.goal.x = 4;
  // Pillar of radius 0.3 centred at x = 3: the footprint (0.2) touches it when x(t) = 2.5.
  map.circles.push_back({Eigen::Vector2d(3.0, 0.0), 0.3});
  const Trajectory tr = straightRun(map, 1.0, 4.0);
  const VerificationReport r = verifyTrajectory(map, tr);
  REQUIRE(!r.passed);
  const Violation* hit = findViolation(r, ViolationKind::kClearance);
  REQUIRE(hit);
  // x(t) = 2 + 2(t − 2) − (t − 2)²/2 after the midpoint; x = 2.5 + tol at t = 2 + 2 − sqrt(4 − 1).
  const double t_touch = 4 - std::sqrt(4 - 2 * (0.5 + 1e-3));
  CHECK(hit->t_start == Approx(t_touch).margin(2e-3));
  REQUIRE(hit->amount == Approx(-r.min_clearance));
  REQUIRE(r.min_clearance < -0.4);  // it drives through the pillar's centre
  REQUIRE(r.goal_reached);          // the goal itself is fine
}

TEST_CASE("leaving the bounds and exceeding the voltage are caught", "[verify]") {
  Map map = openMap(3.0);
  map.goal.x = 4;
  Trajectory tr = straightRun(map, 1.0, 4.0);
  VerificationReport r = verifyTrajectory(map, tr);
  const Violation* out = findViolation(r, ViolationKind::kBounds);
  REQUIRE(out);
  REQUIRE(out->amount == Approx(4 - 2.8).margin(1e-3));  // x_max − footprint = 2.8
  REQUIRE(!findViolation(r, ViolationKind::kClearance));

  map = openMap();
  map.goal.x = 4;
  map.limits.voltage = 1.0;  // the run needs more
  r = verifyTrajectory(map, tr);
  const Violation* volts = findViolation(r, ViolationKind::kVoltage);
  REQUIRE(volts);
  REQUIRE(volts->t_start == 0);
  REQUIRE(volts->amount == Approx(r.max_voltage - 1.0));
}

TEST_CASE("linear control interpolation is replayed as linear", "[verify]") {
  Map map = openMap(100, 100);
  // U1 ramps from 0 at t = 0 to 41 V at t = 1 s (knots every 0.5 s); the limit is 40 V.
  const Trajectory tr =
      makeLinearTrajectory(map, 1.0, 0.5, [](double t) { return Vec3(41 * t, 0, 0); });
  const VerificationReport r = verifyTrajectory(map, tr);
  const Violation* volts = findViolation(r, ViolationKind::kVoltage);
  REQUIRE(volts);
  CHECK(volts->t_start == Approx(40.0 / 41.0).margin(1.01e-3));
  REQUIRE(r.max_voltage == Approx(41));
  REQUIRE(r.max_state_deviation < 1e-6);
}

TEST_CASE("goal misses, drift from the stored states and a wrong start are reported", "[verify]") {
  Map map = openMap();
  map.goal.x = 4;
  Trajectory tr = straightRun(map, 1.0, 4.0);
  tr.states[150](0) += 0.2;  // the stored path claims something the controls do not do
  VerificationReport r = verifyTrajectory(map, tr);
  const Violation* drift = findViolation(r, ViolationKind::kDeviation);
  REQUIRE(drift);
  REQUIRE(drift->t == Approx(1.5));
  REQUIRE(r.max_state_deviation == Approx(0.2).margin(1e-6));

  map.goal.x = 4.5;
  map.goal.theta = 0.5;
  tr = straightRun(map, 1.0, 4.0);
  r = verifyTrajectory(map, tr);
  REQUIRE(!r.goal_reached);
  REQUIRE(findViolation(r, ViolationKind::kGoalPosition));
  REQUIRE(findViolation(r, ViolationKind::kGoalTheta));
  REQUIRE(r.goal_theta_error == Approx(0.5).margin(1e-6));
  REQUIRE(!findViolation(r, ViolationKind::kGoalSpeed));

  // Cut at the midpoint: at x = 2 moving at 2 m/s.
  map.goal = MapGoal{};
  map.goal.x = 2;
  Trajectory cut = tr;
  cut.states.resize(201);
  cut.controls.resize(201);
  cut.reactions.resize(201);
  cut.t.resize(201);
  r = verifyTrajectory(map, cut);
  REQUIRE(findViolation(r, ViolationKind::kGoalSpeed));
  REQUIRE(r.final_speed == Approx(2).margin(1e-3));
  REQUIRE(!findViolation(r, ViolationKind::kGoalPosition));
  map.goal.stop = false;
  REQUIRE(verifyTrajectory(map, cut).passed);

  map.goal = MapGoal{};
  map.goal.x = 4;
  map.start.x = 0.5;  // the trajectory starts at 0
  r = verifyTrajectory(map, tr);
  REQUIRE(findViolation(r, ViolationKind::kStart));
}

TEST_CASE("a stop goal needs the yaw rate near zero too", "[verify]") {
  Map map = openMap();
  map.goal.x = 0;
  const double lambda = map.vehicle->lambda();
  map.start.v = Vec3(0, 0, 0.5 * lambda);  // spinning at 0.5 rad/s, kept by inverse dynamics
  const Vehicle& vehicle = *map.vehicle;
  const Trajectory tr = makeTrajectory(map, 0.3, 0.05, [&vehicle](double, const Vec3& v) {
    return inverseDynamics(vehicle, v, Vec3::Zero());
  });
  map.goal.theta = 0.15;  // where 0.3 s of spinning ends
  map.goal.theta_tolerance = 0.01;
  const VerificationReport r = verifyTrajectory(map, tr);
  REQUIRE(r.final_yaw_rate == Approx(0.5).margin(1e-6));
  REQUIRE(r.final_speed < 1e-9);
  REQUIRE(findViolation(r, ViolationKind::kGoalYawRate));
  REQUIRE(!findViolation(r, ViolationKind::kGoalTheta));
  REQUIRE(!findViolation(r, ViolationKind::kGoalSpeed));
}

TEST_CASE("violations are listed worst first and bounded in number", "[verify]") {
  Map map = openMap();
  map.goal.x = 4;
  // Eight pillars beside the path, of growing size: each is one clearance episode.
  for (int k = 0; k < 8; ++k)
    map.circles.push_back({Eigen::Vector2d(0.25 + 0.5 * k, 0.3), 0.11 + 0.01 * k});
  const Trajectory tr = straightRun(map, 1.0, 4.0);
  VerificationOptions options;
  options.max_violations = 5;
  const VerificationReport r = verifyTrajectory(map, tr, options);
  REQUIRE(r.violations.size() == 5);
  REQUIRE(r.violation_episodes == 8);
  for (std::size_t k = 1; k < r.violations.size(); ++k)
    REQUIRE(r.violations[k - 1].amount >= r.violations[k].amount);
  REQUIRE(r.violations[0].amount == Approx(-r.min_clearance));
}

TEST_CASE("violation kinds keep their text form in the report's JSON", "[verify]") {
  // The names trajectory files and docs/formats.md use; every kind has its own.
  const std::vector<std::pair<ViolationKind, std::string>> names = {
      {ViolationKind::kReaction, "reaction"},
      {ViolationKind::kClearance, "clearance"},
      {ViolationKind::kVoltage, "voltage"},
      {ViolationKind::kBounds, "bounds"},
      {ViolationKind::kFriction, "friction"},
      {ViolationKind::kGoalPosition, "goal_position"},
      {ViolationKind::kGoalTheta, "goal_theta"},
      {ViolationKind::kGoalSpeed, "goal_speed"},
      {ViolationKind::kGoalYawRate, "goal_yaw_rate"},
      {ViolationKind::kDeviation, "deviation"},
      {ViolationKind::kStart, "start"},
      {ViolationKind::kVehicle, "vehicle"},
      {ViolationKind::kSpeed, "max_speed"},
      {ViolationKind::kYawRate, "max_yaw_rate"},
      {ViolationKind::kAcceleration, "max_acceleration"},
      {ViolationKind::kYawAcceleration, "max_yaw_acceleration"},
      {ViolationKind::kHeading, "heading"},
      {ViolationKind::kKeepIn, "keep_in"},
      {ViolationKind::kWaypoint, "waypoint"},
      {ViolationKind::kWaypointOrder, "waypoint_order"},
      {ViolationKind::kWaypointTheta, "waypoint_theta"},
      {ViolationKind::kWaypointStop, "waypoint_stop"},
  };
  VerificationReport report;
  for (std::size_t k = 0; k < names.size(); ++k)
    report.violations.push_back({double(k), names[k].first, 1.0, double(k), double(k)});
  const auto j = report.toJson();
  REQUIRE(j["violations"].size() == names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    CHECK(std::string(violationName(names[k].first)) == names[k].second);
    CHECK(j["violations"][k]["what"] == names[k].second);
  }
  // A real report writes the same text.
  Map map = openMap();
  map.goal.x = 4;
  map.circles.push_back({Eigen::Vector2d(2, 0.3), 0.2});
  const VerificationReport hit = verifyTrajectory(map, straightRun(map, 1.0, 4.0));
  REQUIRE(findViolation(hit, ViolationKind::kClearance));
  bool written = false;
  const auto hit_json = hit.toJson();  // (a range over a temporary's member would dangle)
  for (const auto& v : hit_json["violations"]) written = written || v["what"] == "clearance";
  CHECK(written);
}

// The task checks (docs/planning.md §5.1): each kind caught on a trajectory that breaks it by a
// known amount, and not on one that keeps it. The straight run peaks at 2 m/s at t = 2 s, x = 2 m.
TEST_CASE("task checks: motion limits are caught by the amount they are exceeded", "[verify]") {
  Map map = openMap();
  map.goal.x = 4;
  const Trajectory tr = straightRun(map, 1.0, 4.0);
  REQUIRE(!verifyTrajectory(map, tr).toJson().contains("tasks"));  // a single move: as before
  map.limits.motion.max_speed = 1.5;
  map.limits.motion.max_acceleration = 0.9;
  VerificationReport r = verifyTrajectory(map, tr);
  INFO(r.summaryText());
  REQUIRE(!r.passed);
  REQUIRE(r.tasks.peak[0] == Approx(2.0).margin(1e-3));
  REQUIRE(r.tasks.peak[2] == Approx(1.0).margin(1e-3));
  REQUIRE(findViolation(r, ViolationKind::kSpeed));
  CHECK(findViolation(r, ViolationKind::kSpeed)->amount == Approx(0.5).margin(5e-3));
  CHECK(findViolation(r, ViolationKind::kSpeed)->t == Approx(2.0).margin(0.01));
  REQUIRE(findViolation(r, ViolationKind::kAcceleration));
  CHECK(findViolation(r, ViolationKind::kAcceleration)->amount == Approx(0.1).margin(5e-3));
  REQUIRE(r.toJson()["tasks"]["peak_speed"].get<double>() == Approx(2.0).margin(1e-3));
  map.limits.motion.max_speed = 2.005;
  map.limits.motion.max_acceleration = 1.01;
  r = verifyTrajectory(map, tr);
  INFO(r.summaryText());
  REQUIRE(r.passed);

  // Spinning up at 2 rad/s² for 0.5 s: yaw rate 1 rad/s at the end.
  Map spin = openMap();
  spin.goal.x = 0;
  const Vehicle& vehicle = *spin.vehicle;
  const double lambda = vehicle.lambda();
  const Trajectory up = makeTrajectory(spin, 0.5, 0.01, [&](double, const Vec3& v) {
    return inverseDynamics(vehicle, v, Vec3(0, 0, 2.0 * lambda));
  });
  spin.goal.stop = false;
  spin.goal.theta = 0.25;
  spin.limits.motion.max_yaw_rate = 0.8;
  spin.limits.motion.max_yaw_acceleration = 1.5;
  r = verifyTrajectory(spin, up);
  INFO(r.summaryText());
  REQUIRE(findViolation(r, ViolationKind::kYawRate));
  CHECK(findViolation(r, ViolationKind::kYawRate)->amount == Approx(0.2).margin(5e-3));
  REQUIRE(findViolation(r, ViolationKind::kYawAcceleration));
  CHECK(findViolation(r, ViolationKind::kYawAcceleration)->amount == Approx(0.5).margin(5e-3));
  spin.limits.motion.max_yaw_rate = 1.005;
  spin.limits.motion.max_yaw_acceleration = 2.01;
  r = verifyTrajectory(spin, up);
  INFO(r.summaryText());
  REQUIRE(r.passed);
}

TEST_CASE("task checks: heading rules and keep-in", "[verify]") {
  Map map = openMap();
  map.goal.x = 4;
  const Trajectory tr = straightRun(map, 1.0, 4.0);  // heading 0 along +x
  auto excess = [&](const HeadingRule& rule) {
    map.heading = rule;
    const VerificationReport r = verifyTrajectory(map, tr);
    const Violation* v = findViolation(r, ViolationKind::kHeading);
    return std::make_pair(v ? v->amount : 0.0, r.tasks.max_heading_excess);
  };
  CHECK(excess({HeadingRuleKind::kFixed, 0.5, Eigen::Vector2d::Zero(), 0.2}).first ==
        Approx(0.3).margin(1e-9));
  CHECK(excess({HeadingRuleKind::kFixed, 0.1, Eigen::Vector2d::Zero(), 0.2}).first == 0);
  CHECK(excess({HeadingRuleKind::kFixed, 0.1, Eigen::Vector2d::Zero(), 0.2}).second ==
        Approx(-0.1).margin(1e-9));
  CHECK(excess({HeadingRuleKind::kTangent, 0, Eigen::Vector2d::Zero(), 0.2}).first == 0);
  // The target at (2, 5): passing it, the angle grows to atan2(5, −2) at the end (x = 4).
  CHECK(excess({HeadingRuleKind::kPointAt, 0, {2, 5}, 0.2}).first ==
        Approx(std::atan2(5.0, -2.0) - 0.2).margin(2e-3));
  CHECK(excess({HeadingRuleKind::kPointAt, 0, {100, 0}, 0.2}).first == 0);
  // Sideways (body y) at heading 0: the tangent rule is a quarter turn off once moving.
  const Vehicle& vehicle = *map.vehicle;
  const Trajectory sideways = makeTrajectory(map, 2.0, 0.01, [&](double, const Vec3& v) {
    return inverseDynamics(vehicle, v, Vec3(0, 0.5, 0));
  });
  map.heading = {HeadingRuleKind::kTangent, 0, Eigen::Vector2d::Zero(), 0.2};
  const VerificationReport r = verifyTrajectory(map, sideways);
  REQUIRE(findViolation(r, ViolationKind::kHeading));
  CHECK(findViolation(r, ViolationKind::kHeading)->amount == Approx(kPi / 2 - 0.2).margin(1e-6));
  // Below kTangentMinSpeed (0.5 t = 0.05 at t = 0.1 s) the rule is not checked.
  CHECK(findViolation(r, ViolationKind::kHeading)->t_start == Approx(0.1).margin(2e-3));

  map.heading = HeadingRule{};
  PolygonObstacle short_box, long_box;
  short_box.vertices = {{-1, -1}, {3, -1}, {3, 1}, {-1, 1}};
  long_box.vertices = {{-1, -1}, {5, -1}, {5, 1}, {-1, 1}};
  map.keep_in = {short_box};
  VerificationReport k = verifyTrajectory(map, tr);
  REQUIRE(findViolation(k, ViolationKind::kKeepIn));
  CHECK(findViolation(k, ViolationKind::kKeepIn)->amount == Approx(4.2 - 3).margin(2e-3));
  map.keep_in = {long_box};
  k = verifyTrajectory(map, tr);
  REQUIRE(k.passed);
  CHECK(k.tasks.min_keep_in_margin == Approx(0.8).margin(1e-4));
}

TEST_CASE("task checks: waypoints passed in order, within tolerance, at rest where asked",
          "[verify]") {
  Map map = openMap();
  map.goal.x = 4;
  const Trajectory tr = straightRun(map, 1.0, 4.0);
  MapWaypoint w;
  w.x = 2;
  map.waypoints = {w};
  VerificationReport r = verifyTrajectory(map, tr);
  INFO(r.summaryText());
  REQUIRE(r.passed);
  REQUIRE(r.tasks.waypoint_times.size() == 1);
  CHECK(r.tasks.waypoint_times[0] == Approx(2.0).margin(1e-3));
  REQUIRE(r.toJson()["tasks"]["waypoint_times"].size() == 1);

  map.waypoints[0].y = 0.5;  // never nearer than 0.5
  r = verifyTrajectory(map, tr);
  REQUIRE(findViolation(r, ViolationKind::kWaypoint));
  CHECK(findViolation(r, ViolationKind::kWaypoint)->amount == Approx(0.4).margin(1e-4));

  map.waypoints[0].y = 0;
  map.waypoints[0].stop = true;  // at 2 m/s there
  map.waypoints[0].theta = 1.0;
  r = verifyTrajectory(map, tr);
  REQUIRE(findViolation(r, ViolationKind::kWaypointStop));
  CHECK(findViolation(r, ViolationKind::kWaypointStop)->amount == Approx(2.0 - 0.1).margin(1e-3));
  REQUIRE(findViolation(r, ViolationKind::kWaypointTheta));
  CHECK(findViolation(r, ViolationKind::kWaypointTheta)->amount == Approx(0.8).margin(1e-9));

  // In order: (3, 0) then (1, 0) cannot be, the second is missed after the first.
  MapWaypoint a, b;
  a.x = 3;
  b.x = 1;
  map.waypoints = {a, b};
  r = verifyTrajectory(map, tr);
  REQUIRE(findViolation(r, ViolationKind::kWaypoint));
  // Recorded times are taken as they are; out of order they fail.
  Trajectory timed = tr;
  timed.waypoint_times = {3.0, 1.0};
  r = verifyTrajectory(map, timed);
  REQUIRE(findViolation(r, ViolationKind::kWaypointOrder));
  map.waypoints = {b, a};
  timed.waypoint_times = {std::sqrt(2.0), 4.0 - std::sqrt(2.0)};  // x = 1 and x = 3
  r = verifyTrajectory(map, timed);
  INFO(r.summaryText());
  REQUIRE(r.passed);
  CHECK(r.tasks.waypoint_times[1] == Approx(4.0 - std::sqrt(2.0)).margin(1e-3));
}
