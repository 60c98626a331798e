// Warm starts of the refinement: Ipopt's multipliers in their mesh-free form (MeshDuals) and back,
// a solution carried to another mesh, Ipopt restarted from its own answer, and the coarse start.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "collocation_problem.hpp"
#include "mesh.hpp"
#include "omniplan/collocation/collocation.hpp"
#include "omniplan/core/verify.hpp"
#include "test_collocation_support.hpp"

using namespace omniplan;

namespace {

CollocationSetup setupOn(const Map& map, std::vector<double> fractions) {
  CollocationSetup setup;
  setup.interval_fractions = std::move(fractions);
  setup.goal_theta = map.goal.theta;
  setup.reaction_margin_extra = 0.005;
  setup.friction_margin_extra = 0.005;
  setup.clearance_margin = 0.001;
  return setup;
}

// Every obstacle at the points of the first half, only the circle (0) after: the rows of a point
// differ along the mesh, as the refinement's selection makes them.
std::vector<std::vector<int>> someObstacles(int points) {
  std::vector<std::vector<int>> selection(points);
  for (int p = 0; p < points; ++p)
    selection[p] = p <= points / 2 ? std::vector<int>{0, 1, 2} : std::vector<int>{0};
  return selection;
}

// Random multipliers on a transcription; 0 for the separating-line angles (free variables).
CollocationDuals randomDuals(const CollocationTranscription& problem, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> positive(0.1, 2.0), any(-2.0, 2.0);
  CollocationDuals duals;
  for (int i = 0; i < problem.variables(); ++i) {
    const bool angle = i > problem.durationIndex();
    duals.lower.push_back(angle ? 0.0 : positive(random));
    duals.upper.push_back(angle ? 0.0 : positive(random));
  }
  for (int r = 0; r < problem.constraints(); ++r) duals.constraints.push_back(any(random));
  return duals;
}

// Variable j of point p in the transcription's layout: per interval a knot's 9, then its
// midpoint's 6 (collocation_problem.hpp).
int pointVariable(int p, int j) {
  return 15 * (p / 2) + (p % 2 ? 9 : 0) + j;
}

}  // namespace

TEST_CASE("warm start: multipliers survive the mesh-free form exactly on their own mesh",
          "[planner][collocation][warm]") {
  const Map map = test::collocationTestMap(true, true);
  CollocationSetup setup = setupOn(map, {0.1, 0.2, 0.15, 0.25, 0.3});
  setup.clearance_obstacles = someObstacles(11);
  const CollocationTranscription problem(map, setup);
  const CollocationDuals duals = randomDuals(problem, 7);
  const MeshDuals free_form = problem.meshDuals(duals, setup.interval_fractions);
  REQUIRE(free_form.points.size() == 11);
  REQUIRE(free_form.intervals.size() == 5);
  const CollocationDuals back = problem.packDuals(free_form);
  REQUIRE(back.fits(problem.variables(), problem.constraints()));
  for (int i = 0; i < problem.variables(); ++i) {
    CHECK(back.lower[i] == Approx(duals.lower[i]).epsilon(1e-12));
    CHECK(back.upper[i] == Approx(duals.upper[i]).epsilon(1e-12));
  }
  for (int r = 0; r < problem.constraints(); ++r)
    CHECK(back.constraints[r] == Approx(duals.constraints[r]).epsilon(1e-12).margin(1e-15));
  // Nothing to carry: Ipopt's own start (all zero here, and not used).
  const CollocationDuals none = problem.packDuals(MeshDuals{});
  CHECK(none.fits(problem.variables(), problem.constraints()));
}

TEST_CASE("warm start: a bisected mesh scales each point's multipliers by its quadrature weight",
          "[planner][collocation][warm]") {
  const Map map = test::collocationTestMap(false, false);
  const CollocationSetup coarse = setupOn(map, {0.25, 0.25, 0.25, 0.25});
  const CollocationTranscription from(map, coarse);
  const CollocationDuals duals = randomDuals(from, 11);
  const MeshDuals free_form = from.meshDuals(duals, coarse.interval_fractions);
  // Interval 1 bisected: points 0 1 2 [3] 4 5 6 7 8 become 0 1 2 (new 3) 4 (new 5) 6 7 8 9 10.
  const CollocationSetup fine = setupOn(map, {0.25, 0.125, 0.125, 0.25, 0.25});
  const CollocationTranscription to(map, fine);
  const CollocationDuals carried = to.packDuals(free_form);
  REQUIRE(carried.fits(to.variables(), to.constraints()));
  // Without obstacles or friction every point has its 3 reaction rows, after 12 rows per interval.
  auto reactionRow = [](int intervals, int p, int i) { return 12 * intervals + 3 * p + i; };
  // Simpson weights by hand: knot (τ_left + τ_right)/6, midpoint 4τ/6.
  struct Case {
    int old_point, new_point;
    double scale;
  };
  const Case cases[] = {
      {0, 0, 1.0},                     // knot 0: 0.25/6 both
      {1, 1, 1.0},                     // midpoint of interval 0: unchanged
      {2, 2, 0.375 / 0.5},             // knot 1: (0.25 + 0.25)/6 → (0.25 + 0.125)/6
      {3, 4, (0.25 / 6) / (1.0 / 6)},  // old midpoint, now a knot: 4·0.25/6 → (0.125 + 0.125)/6
      {4, 6, 0.375 / 0.5},             // knot 2
      {6, 8, 1.0},                     // knot 3: both neighbours whole
      {8, 10, 1.0},                    // knot 4, the last
  };
  for (const Case& c : cases)
    for (int i = 0; i < 3; ++i) {
      INFO("old point " << c.old_point << ", new point " << c.new_point << ", wheel " << i);
      CHECK(carried.constraints[reactionRow(5, c.new_point, i)] ==
            Approx(c.scale * duals.constraints[reactionRow(4, c.old_point, i)]).epsilon(1e-12));
      for (int j = 0; j < (c.old_point % 2 ? 6 : 9); ++j) {
        CHECK(carried.lower[pointVariable(c.new_point, j)] ==
              Approx(c.scale * duals.lower[pointVariable(c.old_point, j)]).epsilon(1e-12));
        CHECK(carried.upper[pointVariable(c.new_point, j)] ==
              Approx(c.scale * duals.upper[pointVariable(c.old_point, j)]).epsilon(1e-12));
      }
    }
  // The knot made of the old midpoint has voltage bounds the midpoint had not: the mean of the
  // densities of the knots either side (old points 2 and 4, equally far), times its weight.
  for (int j = 6; j < 9; ++j) {
    const double density =
        0.5 * (duals.lower[pointVariable(2, j)] + duals.lower[pointVariable(4, j)]) / (0.5 / 6);
    CHECK(carried.lower[pointVariable(4, j)] == Approx(density * (0.25 / 6)).epsilon(1e-12));
  }
  // The new midpoint between knot 1 (old 2) and the old midpoint (old 3): the mean of their
  // densities times its own weight 4·0.125/6.
  const double w_knot = 0.5 / 6, w_mid = 1.0 / 6, w_new = 0.5 / 6;
  for (int i = 0; i < 3; ++i) {
    const double density = 0.5 * (duals.constraints[reactionRow(4, 2, i)] / w_knot +
                                  duals.constraints[reactionRow(4, 3, i)] / w_mid);
    CHECK(carried.constraints[reactionRow(5, 3, i)] == Approx(density * w_new).epsilon(1e-12));
  }
  // Defects: both halves take interval 1's Simpson multipliers, and half its Hermite ones (∝ τ);
  // intervals 0, 2, 3 theirs as they are.
  const int old_of_new[5] = {0, 1, 1, 2, 3};
  for (int k = 0; k < 5; ++k)
    for (int r = 0; r < 12; ++r) {
      const double scale = (r >= 6 && (k == 1 || k == 2)) ? 0.5 : 1.0;
      CHECK(carried.constraints[12 * k + r] ==
            Approx(scale * duals.constraints[12 * old_of_new[k] + r]).epsilon(1e-12));
    }
  // The goal row: as it was.
  CHECK(carried.constraints.back() == duals.constraints.back());
}

TEST_CASE("warm start: a solution carried to a bisected mesh keeps its knots and midpoints",
          "[planner][collocation][warm]") {
  const Map map = test::collocationTestMap(false, false);
  const std::vector<double> fractions(6, 1.0 / 6);
  CollocationSetup setup = setupOn(map, fractions);
  const CollocationSolution solved =
      solveCollocation(map, setup, test::straightGuess(map, 6, 3.0), IpoptSettings{});
  REQUIRE(solved.solved());
  CollocationGuess from;
  from.points = solved.points;
  from.duration = solved.duration;
  // Onto its own mesh: the same points.
  const CollocationGuess same = resampleSolution(*map.vehicle, from, fractions, fractions);
  REQUIRE(same.points.size() == from.points.size());
  for (std::size_t p = 0; p < same.points.size(); ++p)
    CHECK((same.points[p] - from.points[p]).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(same.duration == from.duration);
  // Interval 2 bisected: its old midpoint is the new knot 3, and the HS interpolant there is the
  // solved midpoint (the Hermite defect holds at the solution).
  std::vector<double> bisected = fractions;
  CollocationGuess reference = from;
  bisect(*map.vehicle, {2}, bisected, reference, from.duration);
  const CollocationGuess carried = resampleSolution(*map.vehicle, from, fractions, bisected);
  REQUIRE(carried.points.size() == reference.points.size());
  for (std::size_t p = 0; p < carried.points.size(); ++p) {
    INFO("point " << p);
    CHECK((carried.points[p] - reference.points[p]).cwiseAbs().maxCoeff() < 1e-6);
  }
  CHECK((carried.points[6] - from.points[5]).cwiseAbs().maxCoeff() < 1e-6);
}

TEST_CASE("warm start: Ipopt restarted from its answer and multipliers stops at once",
          "[planner][collocation][warm]") {
  const Map map = test::collocationTestMap(true, true);
  const CollocationSetup setup = setupOn(map, std::vector<double>(10, 0.1));
  const CollocationSolution first =
      solveCollocation(map, setup, test::straightGuess(map, 10, 3.0), IpoptSettings{});
  REQUIRE(first.solved());
  REQUIRE_FALSE(first.duals.empty());
  CollocationGuess again;
  again.points = first.points;
  again.duration = first.duration;
  again.separation_angles = first.separation_angles;
  IpoptSettings warm;
  warm.options =
      "mu_strategy monotone\nmu_init 1e-6\nwarm_start_bound_push 1e-9\n"
      "warm_start_mult_bound_push 1e-9\nwarm_start_slack_bound_push 1e-9\nbound_push 1e-9\n"
      "bound_frac 1e-9";
  const CollocationSolution primal_only = solveCollocation(map, setup, again, warm);
  again.duals = first.duals;
  const CollocationSolution primal_dual = solveCollocation(map, setup, again, warm);
  REQUIRE(primal_dual.solved());
  REQUIRE(primal_only.solved());
  INFO("first solve " << first.iterations << " iterations; from its answer "
                      << primal_only.iterations << ", with its multipliers "
                      << primal_dual.iterations);
  CHECK(primal_dual.iterations <= 3);
  CHECK(primal_dual.iterations < primal_only.iterations);
  CHECK(primal_dual.duration == Approx(first.duration).epsilon(1e-6));
}

TEST_CASE("warm start: the coarse start finds the same move and is reported",
          "[planner][collocation][warm]") {
  const Map map = test::collocationTestMap(true, true);
  const Trajectory initial = test::straightInitialTrajectory(map, 8.0, 81);
  RefinementOptions options;
  options.intervals = 60;
  const RefinementResult coarse = refineTrajectory(map, initial, options);
  options.coarse_intervals = 0;
  const RefinementResult direct = refineTrajectory(map, initial, options);
  REQUIRE(coarse.success());
  REQUIRE(direct.success());
  REQUIRE(coarse.coarse_start);
  CHECK(coarse.coarse_start->intervals == 30);
  CHECK(coarse.coarse_start->ipopt_status == "Solve_Succeeded");
  CHECK_FALSE(coarse.coarse_start->verified);  // only the rounds at K are verified
  CHECK_FALSE(direct.coarse_start);
  CHECK(coarse.rounds.front().intervals == 60);
  CHECK(coarse.firstSolveTime() ==
        Approx(coarse.coarse_start->ipopt_time + coarse.rounds.front().ipopt_time));
  CHECK(coarse.iterations >= coarse.coarse_start->iterations + coarse.rounds.front().iterations);
  INFO("coarse start " << coarse.trajectory.duration() << " s, direct "
                       << direct.trajectory.duration() << " s");
  CHECK(std::abs(coarse.trajectory.duration() - direct.trajectory.duration()) <=
        0.01 * direct.trajectory.duration());
  CHECK(verifyTrajectory(map, coarse.trajectory).passed);
  // The trajectory file says where the first round started.
  const nlohmann::json& record = coarse.trajectory.verification["refinement"]["coarse_start"];
  CHECK(record["intervals"] == 30);
  CHECK(record["ipopt_iterations"] == coarse.coarse_start->iterations);
  CHECK(direct.trajectory.verification["refinement"]["coarse_start"].is_null());
  // No coarser mesh to start from: none.
  options.coarse_intervals = 60;
  CHECK_FALSE(refineTrajectory(map, initial, options).coarse_start);
}
