// Motion limits, heading rules and keep-in (constraints/motion_limits, heading_rule, keep_in):
// values against the physical quantities computed another way, and every gradient and Hessian
// against finite differences.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "omniplan/constraints/heading_rule.hpp"
#include "omniplan/constraints/keep_in.hpp"
#include "omniplan/constraints/motion_limits.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/simulate.hpp"
#include "test_support/finite_difference.hpp"
#include "test_support/random_vehicle.hpp"

using namespace omniplan;
using Vec6 = Eigen::Matrix<double, 6, 1>;

TEST_CASE("motion limit margins: values, gradients and Hessians", "[constraints][gradient]") {
  std::mt19937 rng(15);
  for (int trial = 0; trial < 20; ++trial) {
    const Vehicle vehicle(test::randomVehicleParams(rng));
    Vec6 z;
    for (int k = 0; k < 6; ++k) z(k) = test::uniform(rng, -2, 2);
    const Vec3 v = z.head<3>(), U = z.tail<3>();
    // The acceleration of S another way: the world-frame velocity of S a short time apart.
    const double theta = test::uniform(rng, -3, 3), dt = 1e-6;
    auto world_velocity = [&](double t) {
      const Vec3 vt = v + t * vdot(vehicle, v, U);
      const double th = theta + t * vt(2) / vehicle.lambda();
      return Eigen::Vector2d(vt(0) * std::cos(th) - vt(1) * std::sin(th),
                             vt(0) * std::sin(th) + vt(1) * std::cos(th));
    };
    const double accel_fd = ((world_velocity(dt) - world_velocity(-dt)) / (2 * dt)).norm();
    CHECK(accelerationOfS(vehicle, v, U) == Approx(accel_fd).epsilon(1e-6));
    // The vector too (the path profile's acceleration caps use it): R(θ) times it.
    const Eigen::Vector2d world_accel_fd = (world_velocity(dt) - world_velocity(-dt)) / (2 * dt);
    const Eigen::Vector2d platform =
        accelerationOfSInPlatformFrame(vehicle, v, vdot(vehicle, v, U));
    const Eigen::Vector2d world(platform(0) * std::cos(theta) - platform(1) * std::sin(theta),
                                platform(0) * std::sin(theta) + platform(1) * std::cos(theta));
    CHECK((world - world_accel_fd).norm() < 1e-6 * (1 + world_accel_fd.norm()));
    CHECK(speedOfS(v) == Approx(poseRate(vehicle, theta, v).head<2>().norm()));
    CHECK(yawRate(vehicle, v) == Approx(poseRate(vehicle, theta, v)(2)));

    for (int k = 0; k < kMotionLimitKinds; ++k) {
      const auto kind = static_cast<MotionLimitKind>(k);
      const double max = test::uniform(rng, 0.5, 5);
      INFO(motionLimitName(kind));
      const LimitMargin m = motionLimitMargin(vehicle, kind, max, v, U);
      // Same sign as max − |quantity|, equal to (max² − q²)/(2 max).
      const double q = motionQuantity(vehicle, kind, v, U);
      CHECK(m.value == Approx((max * max - q * q) / (2 * max)).margin(1e-9));
      auto value = [&](const Vec6& x) {
        return Eigen::Matrix<double, 1, 1>(
            motionLimitMargin(vehicle, kind, max, x.head<3>(), x.tail<3>()).value);
      };
      const Eigen::Matrix<double, 1, 6> fd = test::centralJacobian<1, 6>(value, z);
      Eigen::Matrix<double, 1, 6> analytic;
      analytic << m.d_v.transpose(), m.d_U.transpose();
      CHECK(test::relativeError(analytic, fd) < 1e-6);
      const Mat6 H = motionLimitHessian(vehicle, kind, max, v, U);
      const Mat6 H_fd = test::centralHessian<6>([&](const Vec6& x) { return value(x)(0); }, z);
      CHECK(test::relativeError(H, H_fd) < 1e-5);
    }
  }
}

TEST_CASE("heading rules: errors, rows, gradients and Hessians", "[constraints][gradient]") {
  std::mt19937 rng(16);
  HeadingRule fixed{HeadingRuleKind::kFixed, 0.7, {}, 0.3};
  HeadingRule tangent{HeadingRuleKind::kTangent, 0, {}, 0.3};
  HeadingRule point_at{HeadingRuleKind::kPointAt, 0, {2.0, -1.0}, 0.3};
  // Errors against hand-computed headings.
  CHECK(headingError(fixed, Vec3(0, 0, 0.7 + 2 * kPi + 0.1), Vec3::Zero()) == Approx(0.1));
  CHECK(headingError(point_at, Vec3(2, 1, -kPi / 2 + 0.2), Vec3::Zero()) == Approx(0.2));
  // Tangent: moving along world +y with the heading at 0 is a quarter turn off.
  CHECK(headingError(tangent, Vec3(0, 0, 0), Vec3(0, 1, 0)) == Approx(kPi / 2));
  CHECK(headingError(tangent, Vec3(0, 0, 0), Vec3(0, 0.5 * kTangentMinSpeed, 0)) == 0);
  CHECK(headingRowCount(HeadingRule{}) == 0);
  CHECK(headingMargin(HeadingRule{}, Vec3::Zero(), Vec3::Zero()).value > 1e300);

  for (int trial = 0; trial < 50; ++trial) {
    Vec6 z;  // pose, v
    for (int k = 0; k < 6; ++k) z(k) = test::uniform(rng, -3, 3);
    for (const HeadingRule& rule : {fixed, tangent, point_at}) {
      INFO(headingRuleName(rule.kind));
      const Vec3 pose = z.head<3>(), v = z.tail<3>();
      // The smallest row holds exactly when the error is within the tolerance (tangent: where
      // the velocity has a heading).
      const double error = headingError(rule, pose, v);
      if (rule.kind != HeadingRuleKind::kTangent || std::hypot(v(0), v(1)) > kTangentMinSpeed)
        CHECK((headingMargin(rule, pose, v).value >= 0) == (error <= rule.tolerance));
      for (int row = 0; row < headingRowCount(rule); ++row) {
        const HeadingRowValue r = headingRow(rule, row, pose, v);
        auto value = [&](const Vec6& x) {
          return Eigen::Matrix<double, 1, 1>(headingRow(rule, row, x.head<3>(), x.tail<3>()).value);
        };
        Eigen::Matrix<double, 1, 6> analytic;
        analytic << r.d_pose.transpose(), r.d_v.transpose();
        CHECK(test::relativeError(analytic, test::centralJacobian<1, 6>(value, z)) < 1e-6);
        const Mat6 H_fd = test::centralHessian<6>([&](const Vec6& x) { return value(x)(0); }, z);
        Mat6 H = Mat6::Zero();
        H.topLeftCorner<3, 3>() = headingRowHessian(rule, row, pose);
        CHECK(test::relativeError(H, H_fd) < 1e-5);
      }
    }
  }
}

TEST_CASE("keep-in: rows are distances to the edges minus the footprint", "[constraints]") {
  PolygonObstacle square;
  square.vertices = {{0, 0}, {4, 0}, {4, 2}, {0, 2}};
  PolygonObstacle triangle;
  triangle.vertices = {{-1, -1}, {6, -1}, {-1, 6}};
  const KeepInCondition keep_in(0.2, {square, triangle});
  REQUIRE(keep_in.rowCount() == 7);
  // Nearest edge at (3.7, 0.6): the square's x = 4 at 0.3 (the hypotenuse is 0.7/√2 away).
  CHECK(keep_in.value({3.7, 0.6}).value == Approx(0.3 - 0.2));
  CHECK(keep_in.value({3.7, 0.6}).gradient.isApprox(Eigen::Vector2d(-1, 0)));
  // The triangle's hypotenuse x + y = 5 is nearest at (3, 1.9): (5 − 4.9)/√2.
  CHECK(keep_in.value({3, 1.9}).value == Approx(0.1 / std::sqrt(2.0) - 0.2));
  CHECK(!keep_in.holds({4.1, 1}));
  CHECK(KeepInCondition().value({0, 0}).value > 1e300);
}
