// The mesh policy on hand-made verification reports: which intervals the next round bisects, how
// far the node margins tighten, and when the refinement restarts with every obstacle.
#include <catch2/catch.hpp>

#include <set>
#include <vector>

#include "mesh.hpp"
#include "mesh_policy.hpp"
#include "test_collocation_support.hpp"

using namespace omniplan;

namespace {

constexpr double kDuration = 4;  // s: with four equal intervals, interval k is [k, k + 1) s

// Four equal intervals, the default node margins, every obstacle everywhere.
CollocationSetup fourIntervals() {
  CollocationSetup setup;
  setup.interval_fractions.assign(4, 0.25);
  setup.reaction_margin_extra = 0.005;
  setup.friction_margin_extra = 0.005;
  setup.clearance_margin = 0.001;
  return setup;
}

// A written trajectory on that mesh standing at `position` (only its times and positions count).
Trajectory standingAt(const CollocationSetup& setup, const Eigen::Vector2d& position) {
  Trajectory trajectory;
  for (double s : pointTimes(setup.interval_fractions)) {
    trajectory.t.push_back(s * kDuration);
    PlanarState state = PlanarState::Zero();
    state.head<2>() = position;
    trajectory.states.push_back(state);
  }
  return trajectory;
}

VerificationReport reportOf(std::vector<Violation> violations) {
  VerificationReport report;
  report.violations = std::move(violations);
  return report;
}

MeshDecision decide(const Map& map, const CollocationSetup& setup, const VerificationReport& report,
                    const Eigen::Vector2d& position,
                    std::vector<double> errors = std::vector<double>(4, 0.0)) {
  const Trajectory candidate = standingAt(setup, position);
  return decideNextMesh(map, {setup, report, candidate, kDuration, std::move(errors)});
}

const Eigen::Vector2d kOpen(0.5, 0.0);  // far from every obstacle of the test map

}  // namespace

TEST_CASE("mesh policy: a reaction violation bisects its interval and tightens its margin",
          "[planner][collocation][mesh]") {
  const Map map = test::collocationTestMap(true, false);
  CollocationSetup setup = fourIntervals();
  MeshDecision next =
      decide(map, setup, reportOf({{1.2, ViolationKind::kReaction, 0.002, 1.1, 1.3}}), kOpen);
  CHECK_FALSE(next.restart_with_every_obstacle);
  CHECK(next.bisect == std::set<int>{1});
  CHECK(next.reaction_margin_extra == Approx(0.007));  // by the excess
  CHECK(next.friction_margin_extra == 0.005);
  CHECK(next.clearance_margin == 0.001);
  // The whole excess at once (here 55 mN, as cluttered's friction rows once needed over four
  // rounds), never past the cap (0.1 N).
  next = decide(map, setup, reportOf({{1.2, ViolationKind::kReaction, 0.055, 1.1, 1.3}}), kOpen);
  CHECK(next.reaction_margin_extra == Approx(0.060));
  next = decide(map, setup, reportOf({{1.2, ViolationKind::kReaction, 0.5, 1.1, 1.3}}), kOpen);
  CHECK(next.reaction_margin_extra == Approx(0.1));
  setup.reaction_margin_extra = 0.098;
  next = decide(map, setup, reportOf({{1.2, ViolationKind::kReaction, 0.01, 1.1, 1.3}}), kOpen);
  CHECK(next.reaction_margin_extra == Approx(0.1));
}

TEST_CASE("mesh policy: an episode over several intervals bisects each of them",
          "[planner][collocation][mesh]") {
  const Map map = test::collocationTestMap(true, false);
  const CollocationSetup setup = fourIntervals();
  const MeshDecision next =
      decide(map, setup, reportOf({{1.5, ViolationKind::kVoltage, 0.1, 0.5, 2.5}}), kOpen);
  CHECK(next.bisect == std::set<int>{0, 1, 2});
  // A voltage violation tightens no node margin.
  CHECK(next.reaction_margin_extra == setup.reaction_margin_extra);
  CHECK(next.friction_margin_extra == setup.friction_margin_extra);
  CHECK(next.clearance_margin == setup.clearance_margin);
}

TEST_CASE("mesh policy: bounds and clearance tighten the clearance margin, friction its own",
          "[planner][collocation][mesh]") {
  const Map map = test::collocationTestMap(true, false);
  const CollocationSetup setup = fourIntervals();
  const MeshDecision next = decide(map, setup,
                                   reportOf({{0.2, ViolationKind::kBounds, 0.001, 0.2, 0.2},
                                             {3.5, ViolationKind::kFriction, 0.01, 3.4, 3.6}}),
                                   kOpen);
  CHECK(next.bisect == std::set<int>{0, 3});
  CHECK(next.clearance_margin == Approx(0.002));       // + the excess, below the 2 mm step
  CHECK(next.friction_margin_extra == Approx(0.015));  // + the excess
  CHECK(next.reaction_margin_extra == setup.reaction_margin_extra);
}

TEST_CASE("mesh policy: replay errors mark the intervals near the worst one",
          "[planner][collocation][mesh]") {
  const Map map = test::collocationTestMap(true, false);
  const CollocationSetup setup = fourIntervals();
  // No violation episodes (a goal one at the end would add the last interval).
  MeshDecision next = decide(map, setup, reportOf({}), kOpen, {1e-3, 2e-4, 3e-4, 1e-7});
  CHECK(next.bisect == std::set<int>{0, 2});  // ≥ a quarter of the worst
  // Below 1e-6 everywhere and no episode: nothing points anywhere, so every interval.
  next = decide(map, setup, reportOf({}), kOpen, {1e-7, 0, 0, 5e-7});
  CHECK(next.bisect == std::set<int>{0, 1, 2, 3});
  next = decide(map, setup, reportOf({{4.0, ViolationKind::kGoalPosition, 0.01, 4.0, 4.0}}), kOpen,
                {1e-7, 0, 0, 5e-7});
  CHECK(next.bisect == std::set<int>{3});
}

TEST_CASE("mesh policy: a clearance violation restarts only where its obstacle had no rows",
          "[planner][collocation][mesh]") {
  const Map map = test::collocationTestMap(true, false);  // circle 0, box 1, triangle 2
  const double footprint = map.vehicle->params().footprint_radius;
  const CircleObstacle& circle = map.circles[0];
  const Eigen::Vector2d into_circle =
      circle.center - Eigen::Vector2d(0, circle.radius + footprint - 0.002);
  const VerificationReport hit = reportOf({{1.2, ViolationKind::kClearance, 0.002, 1.1, 1.3}});
  CollocationSetup setup = fourIntervals();
  // Every obstacle everywhere (no selection): the mesh's fault, never a restart.
  MeshDecision next = decide(map, setup, hit, into_circle);
  CHECK_FALSE(next.restart_with_every_obstacle);
  CHECK(next.bisect == std::set<int>{1});
  CHECK(next.clearance_margin == Approx(0.003));
  // The circle has rows at every point of the episode's interval (points 2–4): no restart.
  setup.clearance_obstacles.assign(9, std::vector<int>{0});
  next = decide(map, setup, hit, into_circle);
  CHECK_FALSE(next.restart_with_every_obstacle);
  // Left out at the interval's midpoint: restart. Left out elsewhere only: no restart.
  setup.clearance_obstacles[3].clear();
  CHECK(decide(map, setup, hit, into_circle).restart_with_every_obstacle);
  setup.clearance_obstacles[3] = {0};
  setup.clearance_obstacles[7].clear();
  CHECK_FALSE(decide(map, setup, hit, into_circle).restart_with_every_obstacle);
  // A bounds violation never restarts, whatever the rows.
  setup.clearance_obstacles.assign(9, std::vector<int>{});
  CHECK_FALSE(
      decide(map, setup, reportOf({{1.2, ViolationKind::kBounds, 0.002, 1.1, 1.3}}), into_circle)
          .restart_with_every_obstacle);
  CHECK(decide(map, setup, hit, into_circle).restart_with_every_obstacle);
}

TEST_CASE("mesh: bisection halves the marked intervals, the old midpoint becoming a knot",
          "[planner][collocation][mesh]") {
  const Map map = test::collocationTestMap(false, false);
  CollocationGuess guess = test::straightGuess(map, 2, 4.0);
  const CollocationGuess before = guess;
  std::vector<double> fractions{0.5, 0.5};
  bisect(*map.vehicle, {1}, fractions, guess, 4.0);
  REQUIRE(fractions == std::vector<double>{0.5, 0.25, 0.25});
  REQUIRE(guess.points.size() == 7);
  for (int p = 0; p <= 2; ++p) CHECK(guess.points[p] == before.points[p]);  // interval 0 kept
  CHECK(guess.points[4] == before.points[3]);                               // midpoint → knot
  CHECK(guess.points[6] == before.points[4]);
  // New midpoints: voltages the mean of their knots', states on the straight line (the Hermite
  // interpolant of an exact solution stays close to it).
  CHECK(
      (guess.points[3].tail<3>() - 0.5 * (before.points[2].tail<3>() + before.points[3].tail<3>()))
          .norm() < 1e-12);
  const CollocationPoint exact = test::straightMovePoint(map, 4.0, 0.625);
  CHECK((guess.points[3].head<6>() - exact.head<6>()).cwiseAbs().maxCoeff() < 0.02);
  const std::vector<double> s = pointTimes(fractions);
  CHECK(s == std::vector<double>{0, 0.25, 0.5, 0.625, 0.75, 0.875, 1.0});
}
