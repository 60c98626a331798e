// Gradients of the condition objects against central finite differences at random states of
// random vehicles (ordinary, Mecanum and mixed rollers, Δ ≠ 0).
#include <catch2/catch.hpp>

#include "omniplan/constraints/no_slip_condition.hpp"
#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/constraints/voltage_box.hpp"
#include "test_support/finite_difference.hpp"
#include "test_support/momentum_balance.hpp"
#include "test_support/random_vehicle.hpp"

using namespace omniplan;
using test::centralJacobian;
using test::relativeError;

namespace {
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat63 = Eigen::Matrix<double, 6, 3>;
}  // namespace

TEST_CASE("NoSlipCondition: smooth values and gradients", "[constraints][gradient]") {
  std::mt19937 rng(81);
  for (int k = 0; k < 18; ++k) {
    const Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(k));
    const NoSlipCondition condition(vehicle, test::uniform(rng, 0.3, 1.2));
    for (int s = 0; s < 15; ++s) {
      const Vec3 v = test::randomVelocity(rng, vehicle), U = test::randomVoltage(rng);
      INFO("vehicle " << k << " v = " << v.transpose() << " U = " << U.transpose());
      Mat63 d_dv, d_dU;
      const Vec6 g = condition.smoothValueWithGradient(v, U, d_dv, d_dU);
      const auto at_v = [&](const Vec3& x) {
        Mat63 a, b;
        return condition.smoothValueWithGradient(x, U, a, b);
      };
      const auto at_U = [&](const Vec3& x) {
        Mat63 a, b;
        return condition.smoothValueWithGradient(v, x, a, b);
      };
      CHECK(relativeError(d_dv, centralJacobian<6, 3>(at_v, v)) < 1e-7);
      CHECK(relativeError(d_dU, centralJacobian<6, 3>(at_U, U)) < 1e-7);
      // The smooth pair encodes μN − |F|.
      const Vec3 value = condition.value(v, U);
      for (int i = 0; i < 3; ++i)
        CHECK(value(i) == Approx(std::min(g(i), g(i + 3))).epsilon(1e-12).margin(1e-12));
      const Vec3 N = reactions(vehicle, v, U), F = traction(vehicle, v, U);
      CHECK((g.head<3>() - (condition.friction() * N - F)).norm() < 1e-12 * (1 + g.norm()));
    }
  }
}

TEST_CASE("ReactionCondition: value, gradients and half-space form", "[constraints][gradient]") {
  std::mt19937 rng(82);
  for (int k = 0; k < 18; ++k) {
    const Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(k));
    const ReactionCondition condition(vehicle, test::uniform(rng, 0.0, 2.0));
    for (int s = 0; s < 15; ++s) {
      const Vec3 v = test::randomVelocity(rng, vehicle), U = test::randomVoltage(rng);
      Mat3 d_dv, d_dU;
      const Vec3 g = condition.valueWithGradient(v, U, d_dv, d_dU);
      // N_i − ε with N from Statement 1's A N = r, assembled independently of A^N … D^N.
      const Vec3 independent =
          test::reactionsFromMomentumTheorems(vehicle, v, U) - Vec3::Constant(condition.margin());
      CHECK(relativeError(g, independent) < 1e-10);
      CHECK(relativeError(d_dv, centralJacobian<3, 3>(
                                    [&](const Vec3& x) { return condition.value(x, U); }, v)) <
            1e-7);
      CHECK(relativeError(d_dU, centralJacobian<3, 3>(
                                    [&](const Vec3& x) { return condition.value(v, x); }, U)) <
            1e-7);
      const Vec3 half_space = condition.halfSpaceNormals() * U + condition.halfSpaceOffsets(v);
      CHECK((half_space - g).norm() < 1e-12 * (1 + g.norm()));
    }
  }
}

TEST_CASE("VoltageBox: gradient away from the kinks", "[constraints][gradient]") {
  std::mt19937 rng(83);
  const VoltageBox box(12.0);
  for (int s = 0; s < 50; ++s) {
    const Vec3 U = test::randomVoltage(rng, 20.0);
    CHECK(relativeError(box.gradient(U),
                        centralJacobian<3, 3>([&](const Vec3& x) { return box.value(x); }, U)) <
          1e-7);
    CHECK(box.holds(box.clamp(U)));
  }
}
