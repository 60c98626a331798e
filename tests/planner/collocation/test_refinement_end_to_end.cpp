// refineTrajectory end to end on maps with obstacles and with friction: every refined trajectory
// passes the dense verification with its clearance and friction margins within tolerance, and
// the refinement record shows the round or restart each case provokes.
#include <catch2/catch.hpp>

#include <vector>

#include "omniplan/collocation/collocation.hpp"
#include "omniplan/core/verify.hpp"
#include "refinement_checks.hpp"
#include "test_collocation_support.hpp"

using namespace omniplan;

namespace {
// The collocation test map with one circle (r = 0.3 m) on the straight line to the goal, so that
// the straight route is blocked; the vehicle's footprint is 0.2 m.
Map blockedMap() {
  Map map = test::collocationTestMap(false, false);
  map.name = "collocation-blocked";
  map.circles.push_back({Eigen::Vector2d(2.0, 0.0), 0.3});
  return map;
}

// A detour above the circle: its footprint stays 0.39 m or more from the circle.
const std::vector<Eigen::Vector2d> kDetour = {Eigen::Vector2d(2.0, 1.0)};

// Dense verification again, independently of the result's own report, and its margins.
void requireVerified(const Map& map, const RefinementResult& result,
                     const RefinementOptions& options) {
  INFO(result.ipopt_status << " " << result.message);
  REQUIRE(result.success());
  const VerificationReport again = verifyTrajectory(map, result.trajectory, options.verification);
  INFO(again.summaryText());
  REQUIRE(again.passed);
  CHECK(again.min_reaction_margin >= -options.verification.reaction_tolerance);
  CHECK(again.min_clearance >= -options.verification.clearance_tolerance);
  if (map.limits.friction) {
    CHECK(again.friction_checked);
    CHECK(again.min_friction_margin >= -options.verification.friction_tolerance);
  }
}

// A round solved from the first guess again with every obstacle: the same mesh as round 0 (K
// intervals) but more constraints (clearance rows for every obstacle at every point).
int restarts(const RefinementResult& result) {
  int count = 0;
  for (std::size_t r = 1; r < result.rounds.size(); ++r)
    if (result.rounds[r].intervals == result.rounds[0].intervals &&
        result.rounds[r].constraints > result.rounds[0].constraints)
      ++count;
  return count;
}
}  // namespace

TEST_CASE("refinement around an obstacle: the clearance rows hold it off the straight line",
          "[planner][collocation][end_to_end]") {
  const Map map = blockedMap();
  const Trajectory initial = test::polylineTrajectory(map, kDetour, 8.0);
  RefinementOptions options;
  options.intervals = 30;
  const RefinementResult result = refineTrajectory(map, initial, options);
  requireVerified(map, result, options);
  // The circle binds: the refined route touches its footprint margin.
  CHECK(result.verification.min_clearance < 0.02);
  CHECK(restarts(result) == 0);
  // No route through the circle: slower than the straight move of the obstacle-free map.
  const Map open = test::collocationTestMap(false, false);
  const RefinementResult straight =
      refineTrajectory(open, test::straightInitialTrajectory(open, 8.0, 81), options);
  REQUIRE(straight.success());
  INFO("around the circle " << result.trajectory.duration() << " s, straight "
                            << straight.trajectory.duration() << " s");
  CHECK(result.trajectory.duration() > straight.trajectory.duration());
  // The collocation may leave the detour for a better route, never for a worse one.
  CHECK(result.trajectory.duration() <= test::profileDuration(map, test::knotPoses(initial)));
}

TEST_CASE("refinement: clearance rows only for obstacles in the window near the guess",
          "[planner][collocation][end_to_end]") {
  Map map = blockedMap();
  // Two obstacles far from the detour (more than 1 m from its footprint).
  map.circles.push_back({Eigen::Vector2d(5.3, -1.4), 0.2});
  BoxObstacle box;
  box.min = Eigen::Vector2d(-0.8, -1.9);
  box.max = Eigen::Vector2d(-0.4, -1.5);
  map.boxes.push_back(box);
  const Trajectory initial = test::polylineTrajectory(map, kDetour, 8.0);
  RefinementOptions windowed;
  windowed.intervals = 30;
  RefinementOptions every = windowed;
  every.clearance_window = 0;  // every obstacle at every point
  const RefinementResult near = refineTrajectory(map, initial, windowed);
  const RefinementResult all = refineTrajectory(map, initial, every);
  requireVerified(map, near, windowed);
  requireVerified(map, all, every);
  REQUIRE(near.rounds[0].intervals == all.rounds[0].intervals);
  // Same mesh, fewer rows: at least the two far obstacles' rows at every collocation point
  // but the fixed start (2K of them) are left out.
  CHECK(all.rounds[0].constraints - near.rounds[0].constraints >= 2 * (2 * windowed.intervals));
  // The far obstacles do not shape the answer.
  CHECK(near.trajectory.duration() == Approx(all.trajectory.duration()).epsilon(1e-3));
  CHECK(restarts(near) == 0);
}

TEST_CASE("refinement: a clearance violation by a left-out obstacle restarts with every obstacle",
          "[planner][collocation][end_to_end]") {
  const Map map = blockedMap();
  const Trajectory initial = test::polylineTrajectory(map, kDetour, 8.0);
  RefinementOptions options;
  options.intervals = 30;
  // From the detour as it is: the shortcut start would pass within the window of the circle.
  options.initial_guess = InitialGuessKind::Retimed;
  options.clearance_window = 0.2;  // the circle (0.39 m from the detour) is left out
  const RefinementResult result = refineTrajectory(map, initial, options);
  requireVerified(map, result, options);
  REQUIRE(result.rounds.size() >= 2);
  // Round 0 straightened the route through the circle and failed verification.
  CHECK_FALSE(result.rounds[0].verified);
  CHECK(restarts(result) == 1);
  CHECK(result.rounds[1].intervals == result.rounds[0].intervals);
  // The circle's row at every collocation point but the fixed start.
  CHECK(result.rounds[1].constraints - result.rounds[0].constraints == 2 * options.intervals);
}

TEST_CASE("refinement with friction: no-slip margins within tolerance, friction binds",
          "[planner][collocation][end_to_end]") {
  const Map map = test::collocationTestMap(false, true);  // μ = 0.8
  const Trajectory initial = test::straightInitialTrajectory(map, 8.0, 81);
  RefinementOptions options;
  options.intervals = 30;
  const RefinementResult result = refineTrajectory(map, initial, options);
  requireVerified(map, result, options);
  CHECK(result.verification.min_friction_margin < 0.05);  // the wheels are at their grip limit
  // The same move without the no-slip rows is faster.
  const Map slippery_free = test::collocationTestMap(false, false);
  const RefinementResult free = refineTrajectory(slippery_free, initial, options);
  REQUIRE(free.success());
  INFO("with mu " << result.trajectory.duration() << " s, without " << free.trajectory.duration()
                  << " s");
  CHECK(result.trajectory.duration() > free.trajectory.duration());
  // And the path-speed profile with the same μ agrees with it along its route.
  const double own_route =
      test::profileDuration(map, test::densePoses(*map.vehicle, result.trajectory));
  INFO("profile on its route " << own_route << " s");
  CHECK(std::abs(result.trajectory.duration() - own_route) <= 0.01 * own_route);
}
