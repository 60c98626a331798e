// refineTrajectory: minimum time with verification by dense replay, mesh refinement, the
// coarse-mesh and Ipopt-failure paths.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "collocation_problem.hpp"
#include "omniplan/collocation/collocation.hpp"
#include "omniplan/constraints/clearance.hpp"
#include "omniplan/core/verify.hpp"
#include "refinement_checks.hpp"
#include "test_collocation_support.hpp"

using namespace omniplan;

TEST_CASE("refinement: straight rest-to-rest move at the reaction limit",
          "[planner][collocation]") {
  const Map map = test::collocationTestMap(false, false);
  const Trajectory initial = test::straightInitialTrajectory(map, 8.0, 81);
  RefinementOptions options;
  options.intervals = 40;
  std::vector<RefinementProgress> reports;
  options.progress_interval = 0;  // every iteration
  options.progress = [&](const RefinementProgress& p) { reports.push_back(p); };
  const RefinementResult result = refineTrajectory(map, initial, options);
  INFO(result.ipopt_status << " " << result.message);
  REQUIRE(result.success());
  // Progress: one report per Ipopt iteration (and its iteration 0) of the coarse start and of
  // every round, in order.
  REQUIRE(!result.rounds.empty());
  REQUIRE(result.coarse_start);
  CHECK(result.coarse_start->intervals == options.coarse_intervals);
  std::size_t expected = result.coarse_start->iterations + 1;
  for (const RefinementRound& round : result.rounds) expected += round.iterations + 1;
  CHECK(reports.size() == expected);
  CHECK(reports.front().coarse_start);
  CHECK(reports.front().intervals == options.coarse_intervals);
  for (std::size_t i = 1; i < reports.size(); ++i) {
    CHECK(reports[i].round >= reports[i - 1].round);
    if (reports[i].round == reports[i - 1].round &&
        reports[i].coarse_start == reports[i - 1].coarse_start)
      CHECK(reports[i].iterations == reports[i - 1].iterations + 1);
    else
      CHECK(reports[i].iterations == 0);
  }
  CHECK(reports[result.coarse_start->iterations + 1].intervals == options.intervals);
  CHECK_FALSE(reports[result.coarse_start->iterations + 1].coarse_start);
  CHECK(reports.back().round == result.mesh_rounds);
  CHECK(reports.back().iterations == result.rounds.back().iterations);
  CHECK(reports.back().objective == Approx(result.trajectory.duration()).epsilon(1e-3));
  const Trajectory& tr = result.trajectory;
  CHECK(tr.stage == "refined");
  CHECK(tr.control_interpolation == ControlInterpolation::Linear);
  // Independent bounds from the path-speed profile (omniplan::profile, same vehicle and limits):
  // along the refined route itself the time-optimal profile must take the refined time (the
  // collocation found that route's optimal timing), and along the initial route no less (the
  // collocation was free to pick a better route).
  const double own_route = test::profileDuration(map, test::densePoses(*map.vehicle, tr));
  const double initial_route = test::profileDuration(map, test::knotPoses(initial));
  INFO("refined " << tr.duration() << " s, profile on its route " << own_route
                  << " s, profile on the initial route " << initial_route << " s");
  CHECK(std::abs(tr.duration() - own_route) <= 0.01 * own_route);
  CHECK(tr.duration() <= initial_route);
  CHECK(tr.t.size() == tr.states.size());
  CHECK(tr.t.size() == tr.controls.size());
  CHECK(tr.t.size() >= static_cast<std::size_t>(2 * options.intervals + 1));
  // What was written is what passes: verify it again, independently of the result's report.
  const VerificationReport again = verifyTrajectory(map, tr, options.verification);
  CHECK(again.passed);
  CHECK(again.min_reaction_margin > -options.verification.reaction_tolerance);
  CHECK(again.max_voltage <= map.limits.voltage + 1e-9);
  CHECK(tr.verification["passed"] == true);
  CHECK(tr.verification["refinement"]["mesh_rounds"] == result.mesh_rounds);
  // Minimum time drives the vehicle to its reaction limit on a good part of the nodes.
  CHECK(result.active_fraction >= 0.1);
  // CPU time (this thread's): each solve's inside the whole's, which one thread cannot spend
  // faster than the wall clock runs.
  double solves_cpu = 0;
  for (const RefinementRound& round : result.rounds) {
    CHECK(round.ipopt_cpu_time > 0);
    CHECK(round.ipopt_cpu_time <= round.ipopt_time + 1e-3);
    solves_cpu += round.ipopt_cpu_time;
  }
  CHECK(solves_cpu <= result.cpu_time);
  CHECK(result.cpu_time <= result.solve_time + 1e-3);
  WARN("straight 4 m: T = " << tr.duration() << " s (initial " << initial.duration()
                            << " s), rounds " << result.mesh_rounds << ", nodes " << tr.t.size()
                            << ", active " << result.active_fraction << ", " << result.solve_time
                            << " s");
}

TEST_CASE("refinement: the ball condition is never faster than the exact one",
          "[planner][collocation]") {
  const Map map = test::collocationTestMap(false, false);
  const Trajectory initial = test::straightInitialTrajectory(map, 8.0, 81);
  RefinementOptions options;
  options.intervals = 30;
  const RefinementResult exact = refineTrajectory(map, initial, options);
  options.condition = ReactionConstraintKind::Ball;
  const RefinementResult ball = refineTrajectory(map, initial, options);
  REQUIRE(exact.success());
  REQUIRE(ball.success());
  CHECK(ball.trajectory.duration() > exact.trajectory.duration());
  CHECK(ball.trajectory.verification["refinement"]["condition"] == "ball");
  WARN("straight 4 m: exact " << exact.trajectory.duration() << " s, ball "
                              << ball.trajectory.duration() << " s");
}

TEST_CASE("refinement: verification catches a deliberately coarse mesh", "[planner][collocation]") {
  const Map map = test::collocationTestMap(false, false);
  const Trajectory initial = test::straightInitialTrajectory(map, 8.0, 81);
  RefinementOptions options;
  options.intervals = 2;
  options.max_mesh_rounds = 0;  // no refinement: the first solve must stand or fall
  const RefinementResult result = refineTrajectory(map, initial, options);
  INFO(result.ipopt_status << " " << result.message);
  REQUIRE(result.status == RefinementStatus::kNotVerified);
  REQUIRE(result.rounds.size() == 1u);
  CHECK(result.rounds.front().status == SolveStatus::kConverged);
  CHECK((result.ipopt_status == "Solve_Succeeded" ||
         result.ipopt_status == "Solved_To_Acceptable_Level"));
  CHECK_FALSE(result.success());
  CHECK_FALSE(result.verification.passed);
  CHECK_FALSE(result.verification.violations.empty());
  CHECK(result.message.find("verification") != std::string::npos);
  CHECK(result.trajectory.t.empty());  // nothing unverified is handed out

  SECTION("and mesh refinement repairs it") {
    options.max_mesh_rounds = 6;
    const RefinementResult refined = refineTrajectory(map, initial, options);
    INFO(refined.ipopt_status << " " << refined.message);
    CHECK(refined.success());
    CHECK(refined.mesh_rounds >= 1);
    CHECK(refined.trajectory.t.size() > 5u);
  }
}

TEST_CASE("refinement: an infeasible instance reports Ipopt's status", "[planner][collocation]") {
  const Map map = test::collocationTestMap(false, false);
  const Trajectory initial = test::straightInitialTrajectory(map, 8.0, 81);
  RefinementOptions options;
  options.intervals = 20;
  options.max_duration = 0.5;  // 4 m from rest to rest in 0.5 s needs ≈ 64 m/s²
  const RefinementResult result = refineTrajectory(map, initial, options);
  INFO(result.ipopt_status << " " << result.message);
  CHECK_FALSE(result.success());
  CHECK(result.status != RefinementStatus::kNotVerified);
  REQUIRE_FALSE(result.rounds.empty());
  CHECK(result.rounds.back().status != SolveStatus::kConverged);
  CHECK(result.ipopt_status != "Solve_Succeeded");
  CHECK(result.ipopt_status != "Solved_To_Acceptable_Level");
  CHECK_FALSE(result.ipopt_status.empty());
  CHECK(result.message.find("Ipopt") != std::string::npos);
  CHECK(result.trajectory.t.empty());
}

TEST_CASE("refinement: a clearance violation restarts only when an obstacle was left out",
          "[planner][collocation]") {
  const Map map = test::collocationTestMap(true, false);  // circle 0, box 1, triangle 2
  const double footprint = map.vehicle->params().footprint_radius;
  // The numbering is CollocationSetup's: circles, then boxes, then polygons.
  const Eigen::Vector2d probe(2.7, -0.4);
  CHECK(obstacleDistance(map, 0, probe) == signedDistance(map.circles[0], probe).value);
  CHECK(obstacleDistance(map, 1, probe) == signedDistance(map.boxes[0], probe).value);
  CHECK(obstacleDistance(map, 2, probe) == signedDistance(map.polygons[0], probe).value);

  // The footprint 2 mm into the circle, clear of the box and the triangle by far more than 5 cm.
  const CircleObstacle& circle = map.circles[0];
  const Eigen::Vector2d into_circle =
      circle.center - Eigen::Vector2d(0, circle.radius + footprint - 0.002);
  REQUIRE(obstacleDistance(map, 0, into_circle) - footprint < 0);
  REQUIRE(obstacleDistance(map, 1, into_circle) - footprint > 0.05);
  REQUIRE(obstacleDistance(map, 2, into_circle) - footprint > 0.05);
  const double band = 0.05;
  std::vector<std::vector<int>> selection(7, std::vector<int>{0});
  CHECK(clearanceRowsCover(map, selection, into_circle, 2, 4, band));
  selection[3].clear();  // the circle left out at one point of the violation's span
  CHECK_FALSE(clearanceRowsCover(map, selection, into_circle, 2, 4, band));
  CHECK(clearanceRowsCover(map, selection, into_circle, 4, 6, band));  // not in this span
  // Within the band but not overlapping still counts: the replay drifts from the knots.
  const Eigen::Vector2d near_circle =
      circle.center - Eigen::Vector2d(0, circle.radius + footprint + 0.03);
  std::vector<std::vector<int>> boxes_only(7, std::vector<int>{1});
  CHECK_FALSE(clearanceRowsCover(map, boxes_only, near_circle, 0, 6, band));
  // No obstacle near the violation: nothing tells which one, so not covered.
  CHECK_FALSE(clearanceRowsCover(map, selection, Eigen::Vector2d(0, 0), 0, 6, band));
}
