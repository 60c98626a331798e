// The robust rows in the transcription (docs/robust.md §5): exact Jacobian against finite
// differences, the nominal problem unchanged without a block, and a robust refinement whose
// corner vehicles keep their wheels loaded and their voltages within U_max − U_reserve.
#include <catch2/catch.hpp>
#include <utility>

#include <cmath>
#include <random>

#include "collocation_problem.hpp"
#include "omniplan/collocation/collocation.hpp"
#include "omniplan/constraints/robust_conditions.hpp"
#include "omniplan/core/robustness.hpp"
#include "test_collocation_support.hpp"
#include "test_support/uncertainty_box.hpp"

using namespace omniplan;

namespace {

CollocationSetup robustSetup(const Map& map, int intervals) {
  CollocationSetup setup;
  setup.interval_fractions.assign(intervals, 1.0 / intervals);
  setup.goal_theta = map.goal.theta;
  setup.reaction_margin_extra = 0.01;
  return setup;
}

std::vector<double> values(const CollocationTranscription& problem, const std::vector<double>& x) {
  std::vector<double> g(problem.constraints());
  problem.constraintValues(x.data(), g.data());
  return g;
}

// The robust maps' block (maps/robust/): mass ±10 %, com_height ±2 cm, com_offset 1 cm, motor_c1
// ±5 %.
Map withRobustMapsBlock(Map map) {
  map.uncertainty.mass = 0.1;
  map.uncertainty.com_height = 0.02;
  map.uncertainty.com_offset = 0.01;
  map.uncertainty.motor_c1 = 0.05;
  return map;
}

// The nominal and the robust refinement of the straight move (K = 40), both successful.
std::pair<RefinementResult, RefinementResult> refineBoth(const Map& nominal_map,
                                                         const Map& robust_map) {
  const Trajectory initial = test::straightInitialTrajectory(robust_map, 8.0, 81);
  RefinementOptions options;
  options.intervals = 40;
  RefinementResult nominal = refineTrajectory(nominal_map, initial, options);
  RefinementResult robust = refineTrajectory(robust_map, initial, options);
  INFO(robust.ipopt_status << " " << robust.message);
  REQUIRE(nominal.success());
  REQUIRE(robust.success());
  return {std::move(nominal), std::move(robust)};
}

}  // namespace

TEST_CASE("robust collocation rows: Jacobian against finite differences", "[planner][robust]") {
  Map map = test::collocationTestMap(true, true);
  map.uncertainty = test::everyToleranceBox();
  const int K = 3;
  const CollocationTranscription problem(map, robustSetup(map, K));
  const Map nominal_map = test::collocationTestMap(true, true);
  const CollocationTranscription nominal(nominal_map, robustSetup(nominal_map, K));
  const RobustConditions rows(*map.vehicle, map.uncertainty, 1, map.limits.voltage, 1,
                              *map.limits.friction);
  // The map sets μ: the no-slip rows of the box too, 2 signs × (m, h, Λ²) corners per wheel.
  REQUIRE(rows.frictionRows() == 48);
  REQUIRE(problem.constraints() == nominal.constraints() + (2 * K + 1) * rows.rows());

  std::vector<double> x = problem.pack(test::straightGuess(map, K, 3.0));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double& xi : x) xi += 0.1 * u(rng) * (1.0 + 0.1 * std::abs(xi));
  const int nnz = problem.jacobianNonzeros();
  std::vector<int> r(nnz), c(nnz);
  std::vector<double> v(nnz);
  problem.jacobianStructure(r.data(), c.data());
  problem.jacobianValues(x.data(), v.data());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(problem.constraints(), problem.variables());
  for (int i = 0; i < nnz; ++i) J(r[i], c[i]) += v[i];
  double worst = 0;
  for (int j = 0; j < problem.variables(); ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
    std::vector<double> xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    const std::vector<double> gp = values(problem, xp), gm = values(problem, xm);
    for (int i = 0; i < problem.constraints(); ++i)
      worst = std::max(worst,
                       std::abs((gp[i] - gm[i]) / (2 * h) - J(i, j)) / (1.0 + std::abs(J(i, j))));
  }
  CHECK(worst < 1e-6);
}

TEST_CASE("robust collocation rows: without a block the problem is the nominal one",
          "[planner][robust]") {
  const Map nominal_map = test::collocationTestMap(true, false);
  Map reserve_only = nominal_map;
  reserve_only.uncertainty.voltage_reserve = 3.0;  // a reserve alone makes no box
  const CollocationTranscription a(nominal_map, robustSetup(nominal_map, 4));
  const CollocationTranscription b(reserve_only, robustSetup(reserve_only, 4));
  REQUIRE(a.constraints() == b.constraints());
  REQUIRE(a.jacobianNonzeros() == b.jacobianNonzeros());
  REQUIRE(a.hessianNonzeros() == b.hessianNonzeros());
  const std::vector<double> x = a.pack(test::straightGuess(nominal_map, 4, 3.0));
  REQUIRE(values(a, x) == values(b, x));
  // With a block, the nominal rows keep their values: each point's robust rows come after them.
  Map robust = nominal_map;
  robust.uncertainty = test::everyToleranceBox();
  const CollocationTranscription c(robust, robustSetup(robust, 4));
  const std::vector<double> ga = values(a, x), gc = values(c, x);
  REQUIRE(gc.size() > ga.size());
  for (int row = 0; row < 12 * 4; ++row) REQUIRE(ga[row] == gc[row]);  // the defects
}

TEST_CASE("robust collocation rows: the closed-loop reserves tighten the robust rows only",
          "[planner][robust]") {
  // docs/robust.md §5: reaction_reserve δ_N lifts every robust reaction row's floor, and
  // friction_reserve δ_μ lowers the robust no-slip rows' μ; nothing else moves.
  Map map = test::collocationTestMap(true, true);
  map.uncertainty = test::everyToleranceBox();
  Map reserved = map;
  reserved.uncertainty.reaction_reserve = 0.5;
  reserved.uncertainty.friction_reserve = 0.1;
  const int K = 4;
  const CollocationTranscription a(map, robustSetup(map, K)), b(reserved, robustSetup(map, K));
  REQUIRE(a.constraints() == b.constraints());
  REQUIRE(a.jacobianNonzeros() == b.jacobianNonzeros());
  const std::vector<double> x = a.pack(test::straightGuess(map, K, 3.0));
  const std::vector<double> ga = values(a, x), gb = values(b, x);
  const RobustConditions rows(*map.vehicle, map.uncertainty, 1, map.limits.voltage, 1,
                              *map.limits.friction);
  int shifted = 0, tightened = 0;
  for (std::size_t r = 0; r < ga.size(); ++r) {
    if (ga[r] == gb[r]) continue;
    if (std::abs(ga[r] - gb[r] - 0.5) < 1e-12)
      ++shifted;
    else if (gb[r] < ga[r])
      ++tightened;
  }
  CHECK(shifted == (2 * K + 1) * rows.reactionRows());
  CHECK(tightened == (2 * K + 1) * rows.frictionRows());
}

TEST_CASE(
    "robust collocation rows: the clearance reserve widens the footprint in the "
    "clearance rows only",
    "[planner][robust]") {
  // docs/robust.md §1: clearance_reserve δ_c adds to the footprint in every clearance row of a
  // robust map (the hull rows n·(p − V) − keep_out move by exactly δ_c, the circle rows
  // (‖d‖² − ρ²)/(2ρ) fall, the position bounds move in by δ_c); without a box it does nothing.
  Map map = withRobustMapsBlock(test::collocationTestMap(true, true));
  Map reserved = map;
  reserved.uncertainty.clearance_reserve = 0.004;
  const int K = 4;
  CollocationSetup setup = robustSetup(map, K);
  const CollocationTranscription a(map, setup), b(reserved, setup);
  REQUIRE(a.constraints() == b.constraints());
  const std::vector<double> x = a.pack(test::straightGuess(map, K, 3.0));
  const std::vector<double> ga = values(a, x), gb = values(b, x);
  int shifted = 0, lowered = 0, other = 0;
  for (std::size_t r = 0; r < ga.size(); ++r) {
    if (ga[r] == gb[r]) continue;
    if (std::abs(ga[r] - gb[r] - 0.004) < 1e-12)
      ++shifted;
    else if (gb[r] < ga[r])  // a circle row: by δ_c (‖d‖² + ρ'ρ)/(2ρ'ρ) ≥ δ_c, ρ' = ρ + δ_c
      ++lowered;
    else
      ++other;
  }
  CHECK(shifted > 0);
  CHECK(lowered > 0);
  CHECK(other == 0);
  const int n = a.variables(), m = a.constraints();
  std::vector<double> xl_a(n), xu_a(n), gl_a(m), gu_a(m), xl_b(n), xu_b(n), gl_b(m), gu_b(m);
  a.bounds(xl_a.data(), xu_a.data(), gl_a.data(), gu_a.data());
  b.bounds(xl_b.data(), xu_b.data(), gl_b.data(), gu_b.data());
  int moved_in = 0;
  for (int k = 0; k < n; ++k) {
    if (xl_a[k] == xl_b[k] && xu_a[k] == xu_b[k]) continue;
    REQUIRE(xl_b[k] - xl_a[k] == Approx(0.004));
    REQUIRE(xu_a[k] - xu_b[k] == Approx(0.004));
    ++moved_in;
  }
  CHECK(moved_in == 2 * (2 * K + 1) - 2);  // x and y of every point but the fixed start
  REQUIRE(gl_a == gl_b);
  REQUIRE(gu_a == gu_b);

  // Without a box the reserve is no robust map's: the nominal problem is unchanged.
  Map nominal = test::collocationTestMap(true, true), nominal_reserved = nominal;
  nominal_reserved.uncertainty.clearance_reserve = 0.004;
  const CollocationTranscription c(nominal, setup), d(nominal_reserved, setup);
  REQUIRE(values(c, c.pack(test::straightGuess(nominal, K, 3.0))) ==
          values(d, d.pack(test::straightGuess(nominal, K, 3.0))));
}

TEST_CASE("robust refinement: every corner vehicle keeps N_i >= eps, and it costs time",
          "[planner][robust][collocation]") {
  const Map nominal_map = test::collocationTestMap(false, false);
  const Map map = withRobustMapsBlock(nominal_map);
  const auto [nominal, robust] = refineBoth(nominal_map, map);
  REQUIRE_FALSE(nominal.robust);
  REQUIRE(robust.robust);
  // The open-loop corner check at the knots: the rows hold there (to the solver's tolerance).
  const RobustVertexReport& check = *robust.robust;
  INFO("robust check: min N - eps " << check.min_reaction_margin << " N, max |U| "
                                    << check.max_voltage << " V of " << check.voltage_allowance);
  CHECK(check.min_reaction_margin > -1e-6);
  CHECK(check.max_voltage <= check.voltage_allowance + 1e-6);
  CHECK(robust.trajectory.verification["refinement"]["robust_vertices"]["passed"] ==
        check.passed());
  // The nominal plan fails the same check: it sits on N_i = eps for the file's vehicle.
  const RobustVertexReport nominal_check = checkRobustVertices(map, nominal.trajectory);
  CHECK(nominal_check.min_reaction_margin < -0.1);
  // Robustness costs time, but not much on a straight move.
  const double price = robust.trajectory.duration() / nominal.trajectory.duration() - 1;
  WARN("straight move: nominal " << nominal.trajectory.duration() << " s, robust "
                                 << robust.trajectory.duration() << " s (+" << 100 * price
                                 << " %); nominal plan at the corners: min N - eps "
                                 << nominal_check.min_reaction_margin << " N");
  CHECK(price > 0);
  CHECK(price < 0.5);
}

TEST_CASE("robust refinement with friction: every corner vehicle keeps |F_i| <= mu N_i",
          "[planner][robust][collocation]") {
  // μ low enough that no-slip, not the reactions, limits the straight move.
  Map nominal_map = test::collocationTestMap(false, false);
  nominal_map.limits.friction = 0.3;
  const Map map = withRobustMapsBlock(nominal_map);
  const auto [nominal, robust] = refineBoth(nominal_map, map);
  REQUIRE(robust.robust);
  const RobustVertexReport& check = *robust.robust;
  REQUIRE(check.min_friction_margin);
  INFO("robust check: min N - eps " << check.min_reaction_margin << " N, min mu N - |F| "
                                    << *check.min_friction_margin << " N");
  CHECK(check.min_reaction_margin > -1e-6);
  CHECK(*check.min_friction_margin > -1e-6);
  CHECK(check.passed());
  CHECK(robust.trajectory.verification["refinement"]["robust_vertices"].contains(
      "min_friction_margin"));
  // The nominal plan slips at some corner: it sits on |F_i| = μ N_i for the file's vehicle.
  const RobustVertexReport nominal_check = checkRobustVertices(map, nominal.trajectory);
  REQUIRE(nominal_check.min_friction_margin);
  WARN("straight move, mu 0.3: nominal "
       << nominal.trajectory.duration() << " s, robust " << robust.trajectory.duration()
       << " s; nominal plan at the corners: min mu N - |F| " << *nominal_check.min_friction_margin
       << " N");
  CHECK(*nominal_check.min_friction_margin < -0.05);
  CHECK_FALSE(nominal_check.passed());
  CHECK(robust.trajectory.duration() > nominal.trajectory.duration());
}
