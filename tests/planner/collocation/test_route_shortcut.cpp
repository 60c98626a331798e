// shortcutRoute: the shortcut-and-smoothed route the default first guess follows. Clearance is
// checked here by dense sampling with distances computed by hand, not by the code under test.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "omniplan/collocation/collocation.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/verify.hpp"
#include "route_shortcut.hpp"
#include "test_collocation_support.hpp"

using namespace omniplan;

namespace {

// The collocation test map with one more circle on the straight line start–goal, so that the
// shortest way bends round it.
Map blockedMap() {
  Map map = test::collocationTestMap(true, false);
  map.circles.push_back({Eigen::Vector2d(2.0, 0.0), 0.3});
  return map;
}

// Footprint clearance at p from every obstacle and the bounds' walls, by hand (circles, boxes)
// and signedDistance (polygons).
double clearanceAt(const Map& map, const Eigen::Vector2d& p) {
  const double footprint = map.vehicle->params().footprint_radius;
  double nearest = std::min({p.x() - map.bounds_min.x(), map.bounds_max.x() - p.x(),
                             p.y() - map.bounds_min.y(), map.bounds_max.y() - p.y()});
  for (const CircleObstacle& c : map.circles)
    nearest = std::min(nearest, (p - c.center).norm() - c.radius);
  for (const BoxObstacle& b : map.boxes) {
    const Eigen::Vector2d outside = (b.min - p).cwiseMax(p - b.max).cwiseMax(0.0);
    const double inside = std::min(0.0, (b.min - p).cwiseMax(p - b.max).maxCoeff());
    nearest = std::min(nearest, outside.norm() + inside);
  }
  for (const PolygonObstacle& polygon : map.polygons)
    nearest = std::min(nearest, signedDistance(polygon, p).value);
  return nearest - footprint;
}

// Least clearance along the polyline of the states' positions, sampled every millimetre.
double leastClearance(const Map& map, const std::vector<PlanarState>& states) {
  double least = clearanceAt(map, states.front().head<2>());
  for (std::size_t i = 1; i < states.size(); ++i) {
    const Eigen::Vector2d a = states[i - 1].head<2>(), b = states[i].head<2>();
    const int samples = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 1e-3)));
    for (int k = 1; k <= samples; ++k)
      least = std::min(least, clearanceAt(map, a + (double(k) / samples) * (b - a)));
  }
  return least;
}

double pathLength(const std::vector<PlanarState>& states) {
  double length = 0;
  for (std::size_t i = 1; i < states.size(); ++i)
    length += (states[i].head<2>() - states[i - 1].head<2>()).norm();
  return length;
}

// A wide, wiggly detour below the blocking circle, as OMPL might hand over: corners (0, 0),
// (0.6, −0.6), (2.6, −0.6), goal (4, 0), with a 3 cm wiggle, at 2 cm steps; courses wander.
Trajectory detourRoute(const Map& map) {
  const std::vector<Eigen::Vector2d> corners = {
      {0.0, 0.0}, {0.6, -0.6}, {2.6, -0.6}, {map.goal.x, map.goal.y}};
  Trajectory route = test::straightInitialTrajectory(map, 8.0, 2);
  route.t.clear();
  route.states.clear();
  route.controls.clear();
  route.reactions.clear();
  int step = 0;
  for (std::size_t c = 1; c < corners.size(); ++c) {
    const Eigen::Vector2d a = corners[c - 1], b = corners[c];
    const Eigen::Vector2d normal = Eigen::Vector2d(-(b - a).y(), (b - a).x()).normalized();
    const int pieces = static_cast<int>(std::ceil((b - a).norm() / 0.02));
    for (int k = (c == 1 ? 0 : 1); k <= pieces; ++k, ++step) {
      const double s = double(k) / pieces;
      const double wiggle = (k == 0 || k == pieces) ? 0.0 : 0.03 * std::sin(0.7 * step);
      PlanarState state = PlanarState::Zero();
      state << a + s * (b - a) + wiggle * normal, 0.8 * std::sin(0.1 * step), 0, 0, 0;
      route.states.push_back(state);
      route.t.push_back(0.05 * step);
      route.controls.push_back(Vec3::Zero());
    }
  }
  route.states.front().head<3>() << map.start.x, map.start.y, map.start.theta;
  route.states.back()(2) = map.goal.theta;
  return route;
}

}  // namespace

TEST_CASE("route shortcut: segment clearance is exact between samples", "[planner][collocation]") {
  // A circle of radius 0.3 at the origin; the segment y = d from x = −1 to 1 passes it at
  // clearance d − 0.3 − 0.2 (footprint), least at x = 0, between any two samples of a coarse grid.
  Map map = blockedMap();
  map.circles = {{Eigen::Vector2d(2.0, 0.0), 0.3}};
  map.boxes.clear();
  map.polygons.clear();
  const ClearanceCondition condition = clearanceCondition(map);
  auto passes = [&](double d) {
    return segmentKeepsClearance(condition, Eigen::Vector2d(1.0, d), Eigen::Vector2d(3.0, d), 0.01);
  };
  CHECK(passes(0.5 + 0.012));
  CHECK_FALSE(passes(0.5 + 0.008));
  CHECK_FALSE(passes(0.0));
  // Through the wall: the bounds count as an obstacle.
  CHECK_FALSE(segmentKeepsClearance(condition, Eigen::Vector2d(0.0, 0.0),
                                    Eigen::Vector2d(0.0, 1.795), 0.01));
  CHECK(segmentKeepsClearance(condition, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.0, 1.785),
                              0.01));
}

TEST_CASE("route shortcut: clear, shorter, same ends", "[planner][collocation]") {
  const Map map = blockedMap();
  const Trajectory route = detourRoute(map);
  REQUIRE(leastClearance(map, route.states) >= 0.05);  // a fair route to start from
  const Trajectory shortcut = shortcutRoute(map, route);
  REQUIRE(shortcut.states.size() >= 2);
  CHECK(shortcut.t.size() == shortcut.states.size());
  CHECK(shortcut.controls.size() == shortcut.states.size());
  // The ends exactly.
  CHECK(shortcut.states.front() == route.states.front());
  CHECK(shortcut.states.back() == route.states.back());
  CHECK(shortcut.t.front() == route.t.front());
  CHECK(shortcut.t.back() == Approx(route.t.back()).epsilon(1e-12));
  // ≥ 1 cm from every obstacle and wall at every millimetre.
  const double least = leastClearance(map, shortcut.states);
  CHECK(least >= 0.01 - 1e-12);
  // It bends round the blocking circle close to it: the smoothing pulled it tight.
  CHECK(least <= 0.03);
  // The sampled check above tells 1 cm from less: asked for 2 mm, the route comes closer.
  RouteShortcutOptions loose;
  loose.clearance = 0.002;
  const double least_loose = leastClearance(map, shortcutRoute(map, route, loose).states);
  CHECK(least_loose >= 0.002 - 1e-12);
  CHECK(least_loose < 0.01);
  // Never longer; here much shorter. The shortest way round the circle, with the footprint and
  // the clearance (radius 0.51), is the two tangents and the arc between them.
  const double length = pathLength(shortcut.states), original = pathLength(route.states);
  const double R = 0.3 + 0.2 + 0.01, half = 2.0;  // circle at the middle of start–goal
  const double taut = 2 * std::sqrt(half * half - R * R) + R * (M_PI - 2 * std::acos(R / half));
  WARN("shortcut " << length << " m, route " << original << " m, taut string " << taut << " m");
  CHECK(length <= original);
  CHECK(length >= taut - 1e-9);
  CHECK(length <= taut + 0.05);
  // The course: monotone in arc length, the short way from the start's to the goal's.
  for (std::size_t i = 1; i < shortcut.states.size(); ++i)
    CHECK(shortcut.states[i](2) >= shortcut.states[i - 1](2) - 1e-12);
}

TEST_CASE("route shortcut: never longer than a route that is already tight",
          "[planner][collocation]") {
  // A straight route on an open map comes back as the same straight line.
  const Map map = test::collocationTestMap(true, false);
  const Trajectory route = test::straightInitialTrajectory(map, 8.0, 41);
  const Trajectory shortcut = shortcutRoute(map, route);
  CHECK(pathLength(shortcut.states) <= pathLength(route.states) + 1e-12);
  CHECK(pathLength(shortcut.states) == Approx(4.0).epsilon(1e-12));
  for (const PlanarState& state : shortcut.states) CHECK(std::abs(state(1)) < 1e-12);
}

TEST_CASE("refinement from the shortcut route passes dense verification",
          "[planner][collocation]") {
  const Map map = blockedMap();
  const Trajectory route = detourRoute(map);
  RefinementOptions options;
  options.intervals = 40;
  REQUIRE(options.initial_guess == InitialGuessKind::Shortcut);  // the default
  const RefinementResult result = refineTrajectory(map, route, options);
  INFO(result.ipopt_status << " " << result.message);
  REQUIRE(result.success());
  const VerificationReport again = verifyTrajectory(map, result.trajectory);
  CHECK(again.passed);
  CHECK(again.min_clearance >= 0);
  WARN("refined round the circle from the shortcut: T = "
       << result.trajectory.duration() << " s, " << result.iterations << " Ipopt iterations");
}
