// The second derivatives in dynamics/model_hessians.hpp against central differences of the first
// derivatives (model.hpp Jacobians), at random states of random vehicles: ∇²(wᵀg) is the
// Jacobian of the gradient wᵀ∂g/∂(v, U).
#include <catch2/catch.hpp>

#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/model_hessians.hpp"
#include "test_support/finite_difference.hpp"
#include "test_support/random_vehicle.hpp"

using namespace omniplan;
using test::centralJacobian;
using test::relativeError;

namespace {
constexpr double kTolerance = 1e-7;  // the gradients are linear in (v, U): rounding only
constexpr int kVehicles = 16, kStatesPerVehicle = 8;
using Vec4 = Eigen::Vector4d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

template <class Check>
void forRandomStates(Check&& check) {
  std::mt19937 rng(20240611);
  for (int k = 0; k < kVehicles; ++k) {
    const Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(k));
    for (int s = 0; s < kStatesPerVehicle; ++s) {
      const Vec3 v = test::randomVelocity(rng, vehicle), U = test::randomVoltage(rng);
      const Vec3 w = test::randomVoltage(rng);  // any weights
      INFO("vehicle " << k << " state " << s << " v = " << v.transpose() << " U = " << U.transpose()
                      << " w = " << w.transpose());
      check(vehicle, v, U, w);
    }
  }
}

// Central differences of the gradient wᵀ∂g/∂(v, U) from `jacobian(v, U, ∂g/∂v, ∂g/∂U)`: the
// Hessian of wᵀg in (v, U).
template <class JacobianOf>
Mat6 gradientDifferences(JacobianOf&& jacobian, const Vec3& v, const Vec3& U, const Vec3& w) {
  Vec6 x;
  x << v, U;
  return centralJacobian<6, 6>(
      [&](const Vec6& y) {
        Mat3 dv, dU;
        jacobian(Vec3(y.head<3>()), Vec3(y.tail<3>()), dv, dU);
        Vec6 gradient;
        gradient << dv.transpose() * w, dU.transpose() * w;
        return gradient;
      },
      x);
}

// The Hessian in (v, U) of a function whose v–v block is `vv` and whose other blocks are 0.
Mat6 onlyVelocityBlock(const Mat3& vv) {
  Mat6 H = Mat6::Zero();
  H.topLeftCorner<3, 3>() = vv;
  return H;
}
}  // namespace

TEST_CASE("poseRateJacobian matches finite differences of poseRate", "[dynamics][hessian]") {
  forRandomStates([](const Vehicle& vehicle, const Vec3& v, const Vec3& U, const Vec3&) {
    const double theta = U(0);  // any angle
    const Vec4 x(theta, v(0), v(1), v(2));
    const Mat34 fd = centralJacobian<3, 4>(
        [&](const Vec4& y) { return poseRate(vehicle, y(0), Vec3(y.tail<3>())); }, x);
    CHECK(relativeError(poseRateJacobian(vehicle, theta, v), fd) < kTolerance);
  });
}

TEST_CASE("poseRateHessian matches differences of poseRateJacobian", "[dynamics][hessian]") {
  forRandomStates([](const Vehicle& vehicle, const Vec3& v, const Vec3& U, const Vec3& w) {
    const double theta = U(1);
    const Vec4 x(theta, v(0), v(1), v(2));
    const Mat4 fd = centralJacobian<4, 4>(
        [&](const Vec4& y) {
          return Vec4(poseRateJacobian(vehicle, y(0), Vec3(y.tail<3>())).transpose() * w);
        },
        x);
    const Mat4 H = poseRateHessian(theta, v, w);
    CHECK(relativeError(H, fd) < kTolerance);
    CHECK((H - H.transpose()).norm() == 0.0);
  });
}

TEST_CASE("vdotHessian matches differences of vdotJacobian", "[dynamics][hessian]") {
  forRandomStates([](const Vehicle& vehicle, const Vec3& v, const Vec3& U, const Vec3& w) {
    const Mat6 fd = gradientDifferences(
        [&](const Vec3& x, const Vec3&, Mat3& dv, Mat3& dU) { vdotJacobian(vehicle, x, dv, dU); },
        v, U, w);
    const Mat3 H = vdotHessian(vehicle, w);
    CHECK(relativeError(onlyVelocityBlock(H), fd) < kTolerance);
    CHECK(H.norm() > 0);  // A^v ≠ 0 on these vehicles: the check compares something
  });
}

TEST_CASE("tractionHessian matches differences of tractionWithJacobian", "[dynamics][hessian]") {
  forRandomStates([](const Vehicle& vehicle, const Vec3& v, const Vec3& U, const Vec3& w) {
    const Mat6 fd =
        gradientDifferences([&](const Vec3& x, const Vec3& u, Mat3& dv,
                                Mat3& dU) { tractionWithJacobian(vehicle, x, u, dv, dU); },
                            v, U, w);
    const Mat3 H = tractionHessian(vehicle, w);
    CHECK(relativeError(onlyVelocityBlock(H), fd) < kTolerance);
    if (vehicle.params().wheel_spin_inertia > 0) CHECK(H.norm() > 0);
  });
}

TEST_CASE("bilinearHessian with A^N and a unit weight is reactionOffsetHessian",
          "[dynamics][hessian]") {
  forRandomStates([](const Vehicle& vehicle, const Vec3&, const Vec3&, const Vec3&) {
    for (int i = 0; i < 3; ++i) {
      const Mat3 H = bilinearHessian(vehicle.AN(), Vec3::Unit(i), vehicle.lambda());
      CHECK(relativeError(H, reactionOffsetHessian(vehicle, i)) < 1e-14);
    }
  });
}
