// Every analytic derivative in dynamics/model.hpp against central finite differences, at many
// random states of random vehicles (ordinary, Mecanum and mixed rollers, Δ ≠ 0).
#include <catch2/catch.hpp>

#include "omniplan/dynamics/model.hpp"
#include "test_support/finite_difference.hpp"
#include "test_support/momentum_balance.hpp"
#include "test_support/random_vehicle.hpp"

using namespace omniplan;
using test::centralHessian;
using test::centralJacobian;
using test::relativeError;

namespace {
// All functions are quadratic in (v, U), so central differences are exact up to rounding.
constexpr double kTolerance = 1e-7;
constexpr int kVehicles = 24, kStatesPerVehicle = 12;

template <class Check>
void forRandomStates(Check&& check) {
  std::mt19937 rng(20240502);
  for (int k = 0; k < kVehicles; ++k) {
    const Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(k));
    for (int s = 0; s < kStatesPerVehicle; ++s) {
      const Vec3 v = test::randomVelocity(rng, vehicle), U = test::randomVoltage(rng);
      INFO("vehicle " << k << " state " << s << " v = " << v.transpose()
                      << " U = " << U.transpose());
      check(vehicle, v, U);
    }
  }
}
}  // namespace

TEST_CASE("vdotJacobian matches finite differences", "[dynamics][jacobian]") {
  forRandomStates([](const Vehicle& vehicle, const Vec3& v, const Vec3& U) {
    Mat3 dv, dU;
    vdotJacobian(vehicle, v, dv, dU);
    const Mat3 fd_v = centralJacobian<3, 3>([&](const Vec3& x) { return vdot(vehicle, x, U); }, v);
    const Mat3 fd_U = centralJacobian<3, 3>([&](const Vec3& x) { return vdot(vehicle, v, x); }, U);
    CHECK(relativeError(dv, fd_v) < kTolerance);
    CHECK(relativeError(dU, fd_U) < kTolerance);
  });
}

TEST_CASE("reactionOffsetJacobian and reactionsWithJacobian match finite differences",
          "[dynamics][jacobian]") {
  forRandomStates([](const Vehicle& vehicle, const Vec3& v, const Vec3& U) {
    const Mat3 fd_v =
        centralJacobian<3, 3>([&](const Vec3& x) { return reactions(vehicle, x, U); }, v);
    const Mat3 fd_U =
        centralJacobian<3, 3>([&](const Vec3& x) { return reactions(vehicle, v, x); }, U);
    const Mat3 fd_f =
        centralJacobian<3, 3>([&](const Vec3& x) { return reactionOffset(vehicle, x); }, v);
    Mat3 dN_dv, dN_dU;
    reactionsWithJacobian(vehicle, v, U, dN_dv, dN_dU);
    CHECK(relativeError(dN_dv, fd_v) < kTolerance);
    CHECK(relativeError(dN_dU, fd_U) < kTolerance);
    CHECK(relativeError(reactionOffsetJacobian(vehicle, v), fd_f) < kTolerance);
  });
}

TEST_CASE("tractionWithJacobian matches finite differences", "[dynamics][jacobian]") {
  forRandomStates([](const Vehicle& vehicle, const Vec3& v, const Vec3& U) {
    const Mat3 fd_v =
        centralJacobian<3, 3>([&](const Vec3& x) { return traction(vehicle, x, U); }, v);
    const Mat3 fd_U =
        centralJacobian<3, 3>([&](const Vec3& x) { return traction(vehicle, v, x); }, U);
    Mat3 dF_dv, dF_dU;
    tractionWithJacobian(vehicle, v, U, dF_dv, dF_dU);
    CHECK(relativeError(dF_dv, fd_v) < kTolerance);
    CHECK(relativeError(dF_dU, fd_U) < kTolerance);
  });
}

// The values the *WithJacobian functions return, against the momentum theorems they come from
// (docs/model.md §4): N solves A N = r, and the traction reactions F_i r_i give m a_S and Λ² θ̈.
TEST_CASE("reactionsWithJacobian and tractionWithJacobian values satisfy the momentum theorems",
          "[dynamics][jacobian][momentum]") {
  forRandomStates([](const Vehicle& vehicle, const Vec3& v, const Vec3& U) {
    Mat3 a, b;
    const Vec3 N = reactionsWithJacobian(vehicle, v, U, a, b);
    const Vec3 N_independent = test::reactionsFromMomentumTheorems(vehicle, v, U);
    CHECK(relativeError(N, N_independent) < 1e-10);
    const Vec3 F = tractionWithJacobian(vehicle, v, U, a, b);
    const Vec3 required = test::requiredHorizontalResultant(vehicle, v, U);
    CHECK(relativeError(test::horizontalResultant(vehicle, F), required) < 1e-10);
  });
}

TEST_CASE("reactionOffsetHessian matches second differences of f_i", "[dynamics][jacobian]") {
  forRandomStates([](const Vehicle& vehicle, const Vec3& v, const Vec3&) {
    for (int i = 0; i < 3; ++i) {
      INFO("wheel " << i);
      const Mat3 H = reactionOffsetHessian(vehicle, i);
      const Mat3 fd =
          centralHessian<3>([&](const Vec3& x) { return reactionOffset(vehicle, x)(i); }, v);
      CHECK(relativeError(H, fd, 1e-3) < 1e-6);
      // The Hessian is also the derivative of the Jacobian's row i.
      const Mat3 fd_row = centralJacobian<3, 3>(
          [&](const Vec3& x) {
            return Vec3(reactionOffsetJacobian(vehicle, x).row(i).transpose());
          },
          v);
      CHECK(relativeError(H, fd_row) < kTolerance);
      // f_i(v) = ½ vᵀH_i v + b_iᵀv + d_i g exactly (f is quadratic).
      const double quadratic = 0.5 * v.dot(H * v) + vehicle.BN().row(i).dot(v) +
                               vehicle.DN()(i) * vehicle.params().gravity;
      CHECK(std::abs(quadratic - reactionOffset(vehicle, v)(i)) <
            1e-12 * (1 + std::abs(quadratic)));
    }
  });
}

TEST_CASE("poseRate and pseudovelocities are inverse to each other", "[dynamics]") {
  forRandomStates([](const Vehicle& vehicle, const Vec3& v, const Vec3& U) {
    const double theta = U(0);  // any angle
    CHECK((pseudovelocities(vehicle, theta, poseRate(vehicle, theta, v)) - v).norm() <
          1e-12 * (1 + v.norm()));
  });
}
