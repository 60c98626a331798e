#include "omniplan/constraints/motion_limits.hpp"

#include <cmath>

#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/model_hessians.hpp"

namespace omniplan {

Eigen::Vector2d accelerationOfSInPlatformFrame(const Vehicle& vehicle, const Vec3& v,
                                               const Vec3& vdot_value) {
  const double yaw_rate = v(2) / vehicle.lambda();
  return {vdot_value(0) - yaw_rate * v(1), vdot_value(1) + yaw_rate * v(0)};
}

const char* motionLimitName(MotionLimitKind kind) {
  switch (kind) {
    case MotionLimitKind::kSpeed:
      return "max_speed";
    case MotionLimitKind::kYawRate:
      return "max_yaw_rate";
    case MotionLimitKind::kAcceleration:
      return "max_acceleration";
    case MotionLimitKind::kYawAcceleration:
      return "max_yaw_acceleration";
  }
  return "";
}

std::optional<double> motionLimitValue(const MotionLimits& limits, MotionLimitKind kind) {
  return input_ranges::motionCapOf(limits, kind);
}

double speedOfS(const Vec3& v) {
  return std::hypot(v(0), v(1));
}

double yawRate(const Vehicle& vehicle, const Vec3& v) {
  return v(2) / vehicle.lambda();
}

double accelerationOfS(const Vehicle& vehicle, const Vec3& v, const Vec3& U) {
  return accelerationOfSInPlatformFrame(vehicle, v, vdot(vehicle, v, U)).norm();
}

double yawAcceleration(const Vehicle& vehicle, const Vec3& v, const Vec3& U) {
  return vdot(vehicle, v, U)(2) / vehicle.lambda();
}

double motionQuantity(const Vehicle& vehicle, MotionLimitKind kind, const Vec3& v, const Vec3& U) {
  switch (kind) {
    case MotionLimitKind::kSpeed:
      return speedOfS(v);
    case MotionLimitKind::kYawRate:
      return std::abs(yawRate(vehicle, v));
    case MotionLimitKind::kAcceleration:
      return accelerationOfS(vehicle, v, U);
    case MotionLimitKind::kYawAcceleration:
      return std::abs(yawAcceleration(vehicle, v, U));
  }
  return 0;
}

LimitMargin motionLimitMargin(const Vehicle& vehicle, MotionLimitKind kind, double max,
                              const Vec3& v, const Vec3& U) {
  const double inv_lambda = 1.0 / vehicle.lambda();
  LimitMargin out;
  switch (kind) {
    case MotionLimitKind::kSpeed: {
      out.value = (max * max - v(0) * v(0) - v(1) * v(1)) / (2 * max);
      out.d_v = Vec3(-v(0) / max, -v(1) / max, 0);
      break;
    }
    case MotionLimitKind::kYawRate: {
      const double rate = v(2) * inv_lambda;
      out.value = (max * max - rate * rate) / (2 * max);
      out.d_v(2) = -rate * inv_lambda / max;
      break;
    }
    case MotionLimitKind::kAcceleration: {
      Mat3 dvdot_dv, dvdot_dU;
      vdotJacobian(vehicle, v, dvdot_dv, dvdot_dU);
      const Eigen::Vector2d q = accelerationOfSInPlatformFrame(vehicle, v, vdot(vehicle, v, U));
      Eigen::Matrix<double, 2, 3> dq_dv = dvdot_dv.topRows<2>();
      dq_dv(0, 1) -= v(2) * inv_lambda;
      dq_dv(0, 2) -= v(1) * inv_lambda;
      dq_dv(1, 0) += v(2) * inv_lambda;
      dq_dv(1, 2) += v(0) * inv_lambda;
      out.value = (max * max - q.squaredNorm()) / (2 * max);
      out.d_v = -(dq_dv.transpose() * q) / max;
      out.d_U = -(dvdot_dU.topRows<2>().transpose() * q) / max;
      break;
    }
    case MotionLimitKind::kYawAcceleration: {
      Mat3 dvdot_dv, dvdot_dU;
      vdotJacobian(vehicle, v, dvdot_dv, dvdot_dU);
      const double accel = vdot(vehicle, v, U)(2) * inv_lambda;
      out.value = (max * max - accel * accel) / (2 * max);
      out.d_v = -(accel * inv_lambda / max) * dvdot_dv.row(2).transpose();
      out.d_U = -(accel * inv_lambda / max) * dvdot_dU.row(2).transpose();
      break;
    }
  }
  return out;
}

Mat6 motionLimitHessian(const Vehicle& vehicle, MotionLimitKind kind, double max, const Vec3& v,
                        const Vec3& U) {
  const double inv_lambda = 1.0 / vehicle.lambda();
  Mat6 H = Mat6::Zero();
  switch (kind) {
    case MotionLimitKind::kSpeed:
      H(0, 0) = H(1, 1) = -1.0 / max;
      break;
    case MotionLimitKind::kYawRate:
      H(2, 2) = -inv_lambda * inv_lambda / max;
      break;
    case MotionLimitKind::kAcceleration: {
      // margin = (max² − |q|²)/(2 max): ∇² = −(JᵀJ + Σ_i q_i ∇²q_i)/max; q is quadratic in v,
      // linear in U.
      Mat3 dvdot_dv, dvdot_dU;
      vdotJacobian(vehicle, v, dvdot_dv, dvdot_dU);
      const Eigen::Vector2d q = accelerationOfSInPlatformFrame(vehicle, v, vdot(vehicle, v, U));
      Eigen::Matrix<double, 2, 6> J;
      J.leftCols<3>() = dvdot_dv.topRows<2>();
      J.rightCols<3>() = dvdot_dU.topRows<2>();
      J(0, 1) -= v(2) * inv_lambda;
      J(0, 2) -= v(1) * inv_lambda;
      J(1, 0) += v(2) * inv_lambda;
      J(1, 2) += v(0) * inv_lambda;
      Mat3 curvature = vdotHessian(vehicle, Vec3(q(0), q(1), 0));
      // −θ' v2 in q1 and +θ' v1 in q2.
      curvature(1, 2) -= q(0) * inv_lambda;
      curvature(2, 1) -= q(0) * inv_lambda;
      curvature(0, 2) += q(1) * inv_lambda;
      curvature(2, 0) += q(1) * inv_lambda;
      H = -(J.transpose() * J) / max;
      H.topLeftCorner<3, 3>() -= curvature / max;
      break;
    }
    case MotionLimitKind::kYawAcceleration: {
      Mat3 dvdot_dv, dvdot_dU;
      vdotJacobian(vehicle, v, dvdot_dv, dvdot_dU);
      const double accel = vdot(vehicle, v, U)(2) * inv_lambda;
      Eigen::Matrix<double, 1, 6> g;
      g.leftCols<3>() = dvdot_dv.row(2) * inv_lambda;
      g.rightCols<3>() = dvdot_dU.row(2) * inv_lambda;
      H = -(g.transpose() * g) / max;
      H.topLeftCorner<3, 3>() -= accel * inv_lambda * vdotHessian(vehicle, Vec3(0, 0, 1)) / max;
      break;
    }
  }
  return H;
}

}  // namespace omniplan
