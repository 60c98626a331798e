// Task rules in the OMPL stage (docs/planning.md §3.3): validity rejects states and steps over a
// motion limit, off the heading rule or out of a keep-in region; the control sampler prefers
// voltages within the acceleration caps; segment-by-segment plans visit the waypoints in order
// and pass the dense verification.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include <ompl/control/spaces/RealVectorControlSpace.h>

#include "kinodynamic_ompl.hpp"
#include "omniplan/constraints/motion_limits.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/kinodynamic/kinodynamic.hpp"
#include "planner/kinodynamic/kinodynamic_fixtures.hpp"

using namespace omniplan;
namespace ko = omniplan::kinodynamic_ompl;
namespace ob = ompl::base;
namespace oc = ompl::control;
using test::makeState;
using test::setControl;

namespace {

Map tinyMap() {
  return loadMap(std::string(OMNIPLAN_TEST_DATA_DIR) + "/kinodynamic/tiny.json");
}

PlanarState state(double x, double y, double theta, double v1, double v2, double v3) {
  PlanarState s;
  s << x, y, theta, v1, v2, v3;
  return s;
}

Vec3 readControl(const oc::Control* control) {
  const double* u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
  return Vec3(u[0], u[1], u[2]);
}

bool isValidState(const ko::Problem& p, const PlanarState& s) {
  ob::State* st = makeState(p, s, {});
  const bool valid = p.si->isValid(st);
  p.si->freeState(st);
  return valid;
}

// Seed `seed`, ended by the iteration budgets alone (deterministic).
KinodynamicOptions budgetedOptions(unsigned long seed) {
  KinodynamicOptions options;
  options.seed = seed;
  options.time_limit = 600;  // never reached: the budgets end every segment's search
  options.min_improvement_iterations = 3000;
  options.improvement_ratio = 0;
  return options;
}

}  // namespace

TEST_CASE("validity rejects a state over a speed or yaw-rate limit", "[kinodynamic][tasks]") {
  Map map = tinyMap();
  map.limits.motion.max_speed = 0.5;
  map.limits.motion.max_yaw_rate = 1.0;
  const ko::Problem p = ko::makeProblem(map, KinodynamicOptions{});
  const double lambda = map.vehicle->lambda();
  // The slack keeps the planner 1 % inside each limit.
  CHECK(isValidState(p, state(1, 0, 0, 0.3, 0.3, 0)));                // |v_S| = 0.42
  CHECK_FALSE(isValidState(p, state(1, 0, 0, 0.4, 0.3, 0)));          // |v_S| = 0.5
  CHECK(isValidState(p, state(1, 0, 0, 0, 0, 0.95 * lambda)));        // θ̇ = 0.95 rad/s
  CHECK_FALSE(isValidState(p, state(1, 0, 0, 0, 0, -1.0 * lambda)));  // |θ̇| = 1 rad/s
  // Without the limits the same states are valid.
  const Map free_map = tinyMap();
  const ko::Problem q = ko::makeProblem(free_map, KinodynamicOptions{});
  CHECK(isValidState(q, state(1, 0, 0, 0.4, 0.3, 0)));
  CHECK(isValidState(q, state(1, 0, 0, 0, 0, -1.0 * lambda)));
}

TEST_CASE("a step over an acceleration cap is invalid, one within it valid",
          "[kinodynamic][tasks]") {
  Map map = tinyMap();
  map.limits.motion.max_acceleration = 0.5;
  map.limits.motion.max_yaw_acceleration = 2.0;
  const ko::Problem p = ko::makeProblem(map, KinodynamicOptions{});
  ob::State* start = makeState(p, state(1, 0, 0, 0, 0, 0), {});
  ob::State* result = p.si->allocState();
  oc::Control* control = p.si->allocControl();
  const Vehicle& vehicle = *map.vehicle;
  for (double volts : {0.5, 12.0}) {
    // A pure push along +x at rest: U with v̇ = Cv U along (1, 0, 0).
    const Vec3 U = vehicle.Cv().inverse() * Vec3(1, 0, 0);
    const Vec3 push = U * (volts / U.cwiseAbs().maxCoeff());
    const double accel = accelerationOfS(vehicle, Vec3::Zero(), push);
    setControl(control, push);
    p.si->getStatePropagator()->propagate(start, control, 0.05, result);
    INFO("|U| " << volts << " V, acceleration " << accel << " m/s^2");
    CHECK(p.si->isValid(result) == (accel < 0.45));
    CHECK((ko::readMargins(result).task < 0) == (accel > 0.5));
  }
  // A spin-up beyond the yaw acceleration cap.
  const Vec3 spin = vehicle.Cv().inverse() * Vec3(0, 0, 1);
  const Vec3 hard = spin * (20.0 / spin.cwiseAbs().maxCoeff());
  REQUIRE(yawAcceleration(vehicle, Vec3::Zero(), hard) > 2.0);
  setControl(control, hard);
  p.si->getStatePropagator()->propagate(start, control, 0.05, result);
  CHECK_FALSE(p.si->isValid(result));
  p.si->freeState(start);
  p.si->freeState(result);
  p.si->freeControl(control);
}

TEST_CASE("validity rejects states off the heading rule or out of a keep-in region",
          "[kinodynamic][tasks]") {
  Map map = tinyMap();
  map.heading.kind = HeadingRuleKind::kFixed;
  map.heading.theta = 0;
  map.heading.tolerance = 0.3;
  const ko::Problem fixed = ko::makeProblem(map, KinodynamicOptions{});
  CHECK(isValidState(fixed, state(1, 0, 0.25, 0, 0, 0)));
  CHECK_FALSE(isValidState(fixed, state(1, 0, 0.35, 0, 0, 0)));
  CHECK_FALSE(isValidState(fixed, state(1, 0, -0.4, 0, 0, 0)));

  Map point_at = tinyMap();
  point_at.heading.kind = HeadingRuleKind::kPointAt;
  point_at.heading.target = Eigen::Vector2d(1.0, 1.0);  // straight up from (1, 0)
  point_at.heading.tolerance = 0.2;
  point_at.start.theta = std::atan2(1.0, 1.0 - 0.5);  // facing the target from the start
  const ko::Problem pa = ko::makeProblem(point_at, KinodynamicOptions{});
  CHECK(isValidState(pa, state(1, 0, M_PI / 2 + 0.1, 0, 0, 0)));
  CHECK_FALSE(isValidState(pa, state(1, 0, 0, 0, 0, 0)));

  Map kept = tinyMap();
  PolygonObstacle lane;
  lane.vertices = {{0.0, -0.5}, {3.0, -0.5}, {3.0, 0.5}, {0.0, 0.5}};
  kept.keep_in.push_back(lane);
  const ko::Problem k = ko::makeProblem(kept, KinodynamicOptions{});
  const double r = kept.vehicle->params().footprint_radius;
  CHECK(isValidState(k, state(1, 0.5 - r - 0.01, 0, 0, 0, 0)));
  CHECK_FALSE(isValidState(k, state(1, 0.5 - r + 0.01, 0, 0, 0, 0)));
}

TEST_CASE("the state-aware sampler prefers voltages within the acceleration caps",
          "[kinodynamic][tasks]") {
  Map map = tinyMap();
  map.limits.motion.max_acceleration = 0.6;
  const Map free_map = tinyMap();
  const ko::Problem capped = ko::makeProblem(map, KinodynamicOptions{});
  const ko::Problem free = ko::makeProblem(free_map, KinodynamicOptions{});
  const Vec3 v(0.3, 0.1, 0.2);
  auto withinShare = [&](const ko::Problem& p) {
    oc::ControlSamplerPtr sampler = p.si->allocControlSampler();
    oc::Control* control = p.si->allocControl();
    ob::State* at = makeState(p, state(1, 0, 0, v(0), v(1), v(2)), {});
    int within = 0;
    const int samples = 2000;
    for (int k = 0; k < samples; ++k) {
      sampler->sample(control, at);
      if (accelerationOfS(*map.vehicle, v, readControl(control)) <= 0.6 * 0.99) ++within;
    }
    p.si->freeState(at);
    p.si->freeControl(control);
    return static_cast<double>(within) / samples;
  };
  const double capped_share = withinShare(capped), free_share = withinShare(free);
  INFO("within the cap: " << capped_share << " with it, " << free_share << " without");
  CHECK(capped_share > free_share + 0.2);
}

TEST_CASE("segment by segment: the waypoints are passed in order, stopping where asked",
          "[kinodynamic][tasks]") {
  Map map = tinyMap();
  MapWaypoint pass;
  pass.x = 1.1;
  pass.y = 0.45;
  pass.position_tolerance = 0.15;
  MapWaypoint halt;
  halt.x = 1.6;
  halt.y = -0.4;
  halt.theta = 0.5;
  halt.theta_tolerance = 0.3;
  halt.position_tolerance = 0.12;
  halt.stop = true;
  map.waypoints = {pass, halt};
  const KinodynamicOptions options = budgetedOptions(2);
  const KinodynamicResult result = planKinodynamic(map, options);
  REQUIRE(result.status == KinodynamicStatus::kSolved);
  REQUIRE_FALSE(result.stopped_by_time_limit);
  const Trajectory& trajectory = result.trajectory;
  REQUIRE(trajectory.waypoint_times.size() == 2);
  REQUIRE(trajectory.waypoint_times[0] > 0);
  REQUIRE(trajectory.waypoint_times[1] > trajectory.waypoint_times[0]);
  REQUIRE(trajectory.waypoint_times[1] < trajectory.duration());
  // At each passage time: a knot, inside the waypoint's region (and at rest for the stop).
  for (std::size_t w = 0; w < 2; ++w) {
    const auto at =
        std::find(trajectory.t.begin(), trajectory.t.end(), trajectory.waypoint_times[w]);
    REQUIRE(at != trajectory.t.end());
    const PlanarState& s = trajectory.states[at - trajectory.t.begin()];
    const MapWaypoint& wp = map.waypoints[w];
    CHECK(std::hypot(s(0) - wp.x, s(1) - wp.y) <= wp.position_tolerance);
    if (wp.theta) CHECK(angleDistance(s(2), *wp.theta) <= wp.theta_tolerance);
    if (wp.stop) {
      CHECK(std::hypot(s(3), s(4)) <= 0.1);
      CHECK(std::abs(s(5)) / map.vehicle->lambda() <= 0.2);
    }
  }
  // The knots are continuous in time across the junctions, one trajectory.
  for (std::size_t k = 1; k < trajectory.t.size(); ++k)
    REQUIRE(trajectory.t[k] > trajectory.t[k - 1]);
  const VerificationReport report = verifyTrajectory(map, trajectory);
  INFO(report.summaryText());
  CHECK(report.passed);
  // Same seed, same plan.
  const KinodynamicResult again = planKinodynamic(map, options);
  REQUIRE(again.status == KinodynamicStatus::kSolved);
  CHECK(again.trajectory.t == trajectory.t);
  CHECK(again.trajectory.controls == trajectory.controls);
}

TEST_CASE("planned trajectories keep the speed and yaw-rate caps", "[kinodynamic][tasks]") {
  Map map = tinyMap();
  map.limits.motion.max_speed = 0.35;
  map.limits.motion.max_yaw_rate = 0.5;
  KinodynamicOptions options;
  options.seed = 3;
  options.time_limit = 600;
  options.min_improvement_iterations = 3000;
  options.improvement_ratio = 0;
  const KinodynamicResult capped = planKinodynamic(map, options);
  REQUIRE(capped.status == KinodynamicStatus::kSolved);
  const KinodynamicResult free = planKinodynamic(tinyMap(), options);
  REQUIRE(free.status == KinodynamicStatus::kSolved);
  double peak_speed = 0, peak_yaw_rate = 0, free_peak = 0;
  for (const PlanarState& s : capped.trajectory.states) {
    peak_speed = std::max(peak_speed, std::hypot(s(3), s(4)));
    peak_yaw_rate = std::max(peak_yaw_rate, std::abs(s(5)) / map.vehicle->lambda());
  }
  for (const PlanarState& s : free.trajectory.states)
    free_peak = std::max(free_peak, std::hypot(s(3), s(4)));
  INFO("peak speed " << peak_speed << " capped, " << free_peak << " free");
  CHECK(peak_speed <= 0.35);
  CHECK(peak_yaw_rate <= 0.5);
  CHECK(free_peak > 0.35);  // the cap binds
  CHECK(capped.trajectory.duration() > free.trajectory.duration());
  const VerificationReport report = verifyTrajectory(map, capped.trajectory);
  INFO(report.summaryText());
  CHECK(report.passed);
}

TEST_CASE("a segment that starts in a dead end is given up at once and the one before re-planned",
          "[kinodynamic][tasks]") {
  // orbit, seed 5: the second waypoint is reached with the heading 0.18 rad off the target and
  // turning away, so that every control breaks the point_at rule at once; before the dead-end
  // stop this segment spent the rest of the time limit on its start alone.
  const Map map = loadMap(std::string(OMNIPLAN_SOURCE_DIR) + "/maps/orbit.json");
  const KinodynamicOptions options = budgetedOptions(5);
  const KinodynamicResult result = planKinodynamic(map, options);
  REQUIRE(result.status == KinodynamicStatus::kSolved);
  REQUIRE_FALSE(result.stopped_by_time_limit);
  CHECK(result.dead_ends >= 1);
  const VerificationReport report = verifyTrajectory(map, result.trajectory);
  INFO(report.summaryText());
  CHECK(report.passed);
}
