// Per-state evaluations allocate nothing (the counter of test_support/allocation_counter.hpp, for
// the whole test_constraints program).
#include <Eigen/Core>
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>
#include <vector>

#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/constraints/distance_field.hpp"
#include "omniplan/constraints/no_slip_condition.hpp"
#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/constraints/robust_conditions.hpp"
#include "omniplan/constraints/voltage_polytope.hpp"
#include "omniplan/dynamics/model.hpp"
#include "test_support/allocation_counter.hpp"
#include "test_support/random_vehicle.hpp"
#include "test_support/uncertainty_box.hpp"

using namespace omniplan;

TEST_CASE("the allocation counter sees allocations", "[constraints][allocation]") {
  long with_new = 0, with_eigen = 0;
  {
    AllocationCounter counter;
    std::vector<double> values(100, 1.0);
    values.push_back(2.0);
    with_new = counter.count();
  }
  CHECK(with_new > 0);
  {
    AllocationCounter counter;
    Eigen::MatrixXd m = Eigen::MatrixXd::Random(20, 20);
    with_eigen = counter.count();
    CHECK(m.size() == 400);
  }
  if (OMNIPLAN_COUNT_MALLOC) CHECK(with_eigen > 0);
}

TEST_CASE("per-state evaluations and the concise radii allocate nothing",
          "[constraints][allocation]") {
  std::mt19937 rng(91);
  for (int k = 0; k < 3; ++k) {
    const Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(k));
    const Theorem4Bound bound(vehicle);
    const ReactionCondition reaction(vehicle, 0.5);
    const NoSlipCondition no_slip(vehicle, 0.8);
    // Inputs drawn beforehand: the generator itself does not allocate, but keep the scope pure.
    std::vector<Vec3> vs, Us;
    for (int s = 0; s < 200; ++s) {
      vs.push_back(test::randomVelocity(rng, vehicle));
      Us.push_back(test::randomVoltage(rng));
    }
    // Symmetric vehicle too: it is the hard case of Theorem 4.
    const Vehicle symmetric_vehicle(paperSymmetricParams());
    const Theorem4Bound symmetric_bound(symmetric_vehicle);
    double sink = 0;
    long allocations = 0;
    {
      AllocationCounter counter;
      for (std::size_t s = 0; s < vs.size(); ++s) {
        const Vec3& v = vs[s];
        const Vec3& U = Us[s];
        Mat3 a, b;
        Eigen::Matrix<double, 6, 3> c, d;
        Vec3 slope;
        sink += reactions(vehicle, v, U).sum() + reactionsWithJacobian(vehicle, v, U, a, b).sum();
        sink += vdot(vehicle, v, U).sum() + traction(vehicle, v, U).sum();
        vdotJacobian(vehicle, v, a, b);
        sink += a.sum() + tractionWithJacobian(vehicle, v, U, a, b).sum();
        sink += reaction.valueWithGradient(v, U, a, b).sum();
        sink += no_slip.smoothValueWithGradient(v, U, c, d).sum();
        sink += theorem2Radius(vehicle, v, 0.1);
        sink += theorem3Radius(vehicle, v.head<2>().norm(), v(2) / vehicle.lambda(), 0.1);
        const double energy = kineticEnergy(vehicle, v);
        sink += bound.radius(energy, 0.1) + bound.wheelMinima(energy, 0.1, slope).sum();
        sink += bound.minimizer(static_cast<int>(s % 3), energy).sum();
        sink += symmetric_bound.radius(kineticEnergy(symmetric_vehicle, v), 0.1);
        sink += inverseDynamics(vehicle, v, U).sum();
      }
      allocations = counter.count();
    }
    CHECK(std::isfinite(sink));
    CHECK(allocations == 0);
  }
}

TEST_CASE("the voltage polytope at a state allocates nothing", "[constraints][allocation]") {
  std::mt19937 rng(92);
  const Vehicle vehicle = test::randomVehicle(rng);
  const ReactionCondition reaction(vehicle, 0.5);
  const NoSlipCondition no_slip(vehicle, 0.8);
  const VoltageBox box(12);
  std::vector<Vec3> vs, Us;
  for (int s = 0; s < 20; ++s) {
    vs.push_back(test::randomVelocity(rng, vehicle));
    Us.push_back(test::randomVoltage(rng, 12));
  }
  double sink = 0;
  long allocations = 0;
  {
    AllocationCounter counter;
    for (std::size_t s = 0; s < vs.size(); ++s) {
      const VoltagePolytope p = voltagePolytope(reaction, s % 2 ? &no_slip : nullptr, box, vs[s]);
      Vec3 centroid;
      sink += p.bestWorstMargin() + p.margin(Us[s]) + p.slack(Us[s]) + p.rowValues(Us[s]).sum();
      if (p.vertexCentroid(centroid)) sink += centroid.sum();
      sink += p.forEachVertex([&](const Vec3& U) { sink += U(0); });
    }
    allocations = counter.count();
  }
  CHECK(std::isfinite(sink));
  CHECK(allocations == 0);
}

TEST_CASE("the robust rows at a state allocate nothing", "[constraints][allocation][robust]") {
  std::mt19937 rng(92);
  const Vehicle vehicle = test::randomVehicle(rng);
  const RobustConditions robust(vehicle, test::everyToleranceBox(), 1.0, 24, 2.4);
  std::vector<Vec3> vs, Us;
  for (int s = 0; s < 100; ++s) {
    vs.push_back(test::randomVelocity(rng, vehicle));
    Us.push_back(test::randomVoltage(rng));
  }
  RobustRows rows;
  double sum = 0;
  AllocationCounter counter;
  for (int s = 0; s < 100; ++s) {
    robust.evaluate(vs[s], vdot(vehicle, vs[s], Us[s]), rows);
    double reaction = 0, voltage = 0;
    robust.worstMargins(vs[s], vdot(vehicle, vs[s], Us[s]), reaction, voltage);
    sum += rows.value[0] + reaction + voltage;
  }
  CHECK(counter.count() == 0);
  CHECK(std::isfinite(sum));
}

TEST_CASE("the distance field's value allocates nothing", "[constraints][allocation]") {
  std::mt19937 rng(93);
  std::uniform_int_distribution<int> cell(0, 1);
  std::vector<std::uint8_t> blocked(30 * 20);
  for (auto& b : blocked) b = static_cast<std::uint8_t>(cell(rng) * cell(rng));
  const DistanceField field(30, 20, 0.1, Eigen::Vector2d(-1, 2), blocked);
  // Inside the grid, in the spline's margin and beyond it (the Lipschitz extension).
  std::uniform_real_distribution<double> x(-3, 5), y(0, 6);
  std::vector<Eigen::Vector2d> points;
  for (int s = 0; s < 200; ++s) points.emplace_back(x(rng), y(rng));
  double sum = 0;
  AllocationCounter counter;
  for (const Eigen::Vector2d& p : points) {
    const FieldValue f = field.value(p);
    sum += f.value + f.gradient.sum() + f.hessian.sum();
  }
  CHECK(counter.count() == 0);
  CHECK(std::isfinite(sum));
}
