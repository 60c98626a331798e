// The admissible-voltage polytope at a state: its rows against the conditions they come from, the
// best worst-row margin LP and the vertex enumeration against dense sampling of the voltage box,
// and the LP optimum against the symmetric vehicle's closed form (docs/model.md §6).
#include <catch2/catch.hpp>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "omniplan/constraints/voltage_polytope.hpp"
#include "omniplan/dynamics/model.hpp"
#include "test_support/random_vehicle.hpp"

using namespace omniplan;

namespace {

// The box |U_j| ≤ limit sampled on a (n+1)³ grid.
template <class Visit>
void forEachGridVoltage(double limit, int n, Visit&& visit) {
  for (int a = 0; a <= n; ++a)
    for (int b = 0; b <= n; ++b)
      for (int c = 0; c <= n; ++c) visit(Vec3(a, b, c) * (2 * limit / n) - Vec3::Constant(limit));
}

// A random vehicle at a random state with a random margin ε, friction μ and voltage limit;
// every other case has friction.
struct Case {
  Vehicle vehicle;
  double margin, mu, limit;
  Vec3 v;
  bool friction;
  // Conditions on this case's vehicle (valid while the case lives).
  ReactionCondition reaction() const { return ReactionCondition(vehicle, margin); }
  NoSlipCondition noSlip() const { return NoSlipCondition(vehicle, mu); }
  VoltagePolytope polytope(double reaction_slack = 0, double friction_slack = 0) const {
    const NoSlipCondition no_slip = noSlip();
    return voltagePolytope(reaction(), friction ? &no_slip : nullptr, VoltageBox(limit), v,
                           reaction_slack, friction_slack);
  }
};

Case randomCase(std::mt19937& rng, int k) {
  Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(k));
  const double margin = test::uniform(rng, 0, 0.3 * vehicle.staticReactions().minCoeff());
  const double limit = test::uniform(rng, 3, 24);
  const Vec3 v = test::randomVelocity(rng, vehicle, 1.5 * (k % 4), 4.0 * (k % 3));
  return Case{std::move(vehicle), margin, 0.4 + 0.1 * k, limit, v, k % 2 == 1};
}

}  // namespace

TEST_CASE("polytope rows are the conditions' values minus the slack", "[constraints][polytope]") {
  std::mt19937 rng(71);
  for (int k = 0; k < 12; ++k) {
    const Case c = randomCase(rng, k);
    const ReactionCondition reaction = c.reaction();
    const NoSlipCondition no_slip = c.noSlip();
    const VoltageBox box(c.limit);
    const VoltagePolytope p = c.polytope(0.3, 0.2);
    REQUIRE(p.rows == (c.friction ? 9 : 3));
    REQUIRE(p.voltage_limit == c.limit);
    for (int s = 0; s < 50; ++s) {
      const Vec3 U = test::randomVoltage(rng, c.limit);
      const auto values = p.rowValues(U);
      const Vec3 reaction_value = reaction.value(c.v, U) - Vec3::Constant(0.3);
      double expected_margin = reaction_value.minCoeff();
      for (int i = 0; i < 3; ++i)
        CHECK(values(i) == Approx(reaction_value(i)).margin(1e-9 * (1 + std::abs(values(i)))));
      if (c.friction) {
        const Eigen::Matrix<double, 6, 1> smooth =
            no_slip.smoothValue(c.v, U) - Eigen::Matrix<double, 6, 1>::Constant(0.2);
        for (int i = 0; i < 6; ++i)
          CHECK(values(3 + i) == Approx(smooth(i)).margin(1e-9 * (1 + std::abs(smooth(i)))));
        expected_margin = std::min(expected_margin, smooth.minCoeff());
      }
      CHECK(p.margin(U) == Approx(expected_margin).margin(1e-9 * (1 + std::abs(expected_margin))));
      const double box_slack = box.minValue(U);
      CHECK(p.slack(U) == std::min(p.margin(U), box_slack));
      CHECK(p.contains(U) == (p.slack(U) >= 0));
    }
  }
}

TEST_CASE("best worst-row margin: exact LP against a dense grid of the box",
          "[constraints][polytope]") {
  std::mt19937 rng(72);
  int nonempty = 0, empty = 0;
  for (int k = 0; k < 24; ++k) {
    const Case c = randomCase(rng, k);
    VoltagePolytope p = c.polytope();
    // Every third case made empty: G_r U ≤ ‖G_r‖₁ U_max < h_r on the whole box.
    if (k % 3 == 2) p.offsets(k % p.rows) = 1.5 * p.normals.row(k % p.rows).lpNorm<1>() * c.limit;
    const double lp = p.bestWorstMargin();
    const int n = 40;
    double grid = -INFINITY;
    forEachGridVoltage(p.voltage_limit, n,
                       [&](const Vec3& U) { grid = std::max(grid, p.margin(U)); });
    // The grid is never better than the optimum, and within one cell of it.
    const double cell =
        2 * p.voltage_limit / n * p.normals.topRows(p.rows).cwiseAbs().rowwise().sum().maxCoeff();
    INFO("case " << k << ": lp " << lp << ", grid " << grid << ", cell " << cell);
    REQUIRE(lp >= grid - 1e-9 * (1 + std::abs(grid)));
    REQUIRE(lp <= grid + cell);
    (lp >= 0 ? nonempty : empty) += 1;
    // The dynamic-row form used by the start-state check gives the same optimum.
    const double dynamic =
        bestWorstMarginInVoltageBox(p.normals.topRows(p.rows), -p.offsets.head(p.rows), c.limit);
    REQUIRE(dynamic == lp);
  }
  REQUIRE(nonempty > 4);
  REQUIRE(empty > 4);
}

TEST_CASE("vertices: inside, and their hull holds every admissible grid voltage",
          "[constraints][polytope]") {
  std::mt19937 rng(73);
  std::vector<Vec3> inside;
  for (int k = 0; k < 16; ++k) {
    const Case c = randomCase(rng, k);
    const VoltagePolytope p = c.polytope(0.3, 0.2);
    std::vector<Vec3> vertices;
    const int count = p.forEachVertex([&](const Vec3& U) { vertices.push_back(U); });
    REQUIRE(count == static_cast<int>(vertices.size()));
    for (const Vec3& U : vertices) REQUIRE(p.slack(U) >= -1e-9 * p.voltage_limit);
    inside.clear();
    forEachGridVoltage(p.voltage_limit, 30, [&](const Vec3& U) {
      if (p.contains(U)) inside.push_back(U);
    });
    const double best = p.bestWorstMargin();
    INFO("case " << k << ": best margin " << best << ", " << vertices.size() << " vertices, "
                 << inside.size() << " admissible grid voltages");
    if (best < -1e-6) REQUIRE(vertices.empty());
    if (best > 1e-6) REQUIRE(!vertices.empty());
    Vec3 centroid;
    REQUIRE(p.vertexCentroid(centroid) == !vertices.empty());
    if (!vertices.empty()) REQUIRE(p.contains(centroid));
    // Support functions: in every direction the vertices reach at least as far as the samples.
    for (int d = 0; d < 40 && !inside.empty(); ++d) {
      const Vec3 dir = test::randomDirection(rng);
      double vertex_reach = -INFINITY, sample_reach = -INFINITY;
      for (const Vec3& U : vertices) vertex_reach = std::max(vertex_reach, dir.dot(U));
      for (const Vec3& U : inside) sample_reach = std::max(sample_reach, dir.dot(U));
      REQUIRE(vertex_reach >= sample_reach - 1e-9 * p.voltage_limit);
    }
  }
}

TEST_CASE("symmetric vehicle: best worst margin is mg/3 - epsilon when the box allows",
          "[constraints][polytope][symmetric]") {
  // The rows of C^N sum to zero (N1 + N2 + N3 has no U term), so min_i N_i ≤ mean N_i, and the mean
  // of N_i over the wheels is mg/3 at every v (the velocity terms cancel, docs/model.md §6). It is
  // attained where all three N_i are equal, at a voltage that exists since C^N has rank 2 with the
  // range {sum = 0}; when that voltage fits the box the optimum is exactly mg/3 − ε.
  std::mt19937 rng(74);
  int fitted = 0, clipped = 0;
  for (int k = 0; k < 40; ++k) {
    const VehicleParams params = k == 0 ? paperSymmetricParams() : test::randomSymmetricParams(rng);
    const Vehicle vehicle(params);
    const double eps = test::uniform(rng, 0, 1);
    const ReactionCondition reaction(vehicle, eps);
    const VoltageBox box(test::uniform(rng, 1, 24));
    const Vec3 v = test::randomVelocity(rng, vehicle, 2.0, 6.0);
    const double best = voltagePolytope(reaction, nullptr, box, v).bestWorstMargin();
    const double closed = params.mass * params.gravity / 3 - eps;
    const Vec3 f = reactionOffset(vehicle, v);
    const Vec3 equalizing = vehicle.CN().completeOrthogonalDecomposition().solve(
        Vec3::Constant(f.mean()) - f);  // smallest |U| with equal reactions
    // Any U + t(1, 1, 1) equalizes too: centre the box's room along (1, 1, 1).
    const Vec3 centred =
        equalizing - Vec3::Constant(0.5 * (equalizing.maxCoeff() + equalizing.minCoeff()));
    INFO("vehicle " << k << ": best " << best << ", mg/3 - eps " << closed);
    REQUIRE(best <= closed + 1e-9 * closed);
    if (centred.cwiseAbs().maxCoeff() <= box.limit()) {
      REQUIRE(best == Approx(closed).epsilon(1e-10));
      ++fitted;
    } else {
      REQUIRE(best < closed - 1e-9 * closed);
      ++clipped;
    }
  }
  REQUIRE(fitted > 5);
  REQUIRE(clipped > 5);
}
