#pragma once
// Per-state evaluations of the model (docs/model.md §2–§4). All are fixed-size and allocate nothing.
#include <cmath>

#include "omniplan/dynamics/types.hpp"
#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

// ---- Kinematics (docs/model.md §2) ----

// (ẋ, ẏ, θ̇) of S from the course angle θ and the pseudovelocities v.
inline Vec3 poseRate(const Vehicle& vehicle, double theta, const Vec3& v) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {v(0) * c - v(1) * s, v(0) * s + v(1) * c, v(2) / vehicle.lambda()};
}

// Pseudovelocities from (ẋ, ẏ, θ̇) and θ.
inline Vec3 pseudovelocities(const Vehicle& vehicle, double theta, const Vec3& pose_rate) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {pose_rate(0) * c + pose_rate(1) * s, -pose_rate(0) * s + pose_rate(1) * c,
          vehicle.lambda() * pose_rate(2)};
}

// χ̇ = Σ v, wheel rates relative to the platform.
inline Vec3 wheelRates(const Vehicle& vehicle, const Vec3& v) { return vehicle.sigma() * v; }

// T = ½ vᵀ K v.
inline double kineticEnergy(const Vehicle& vehicle, const Vec3& v) {
  return 0.5 * v.dot(vehicle.kinetic() * v);
}

// ---- Forward and inverse dynamics (docs/model.md §3) ----

// v̇ = (A^v v) v3/Λ + B^v v + C^v U
inline Vec3 vdot(const Vehicle& vehicle, const Vec3& v, const Vec3& U) {
  return vehicle.Av() * v * (v(2) / vehicle.lambda()) + vehicle.Bv() * v + vehicle.Cv() * U;
}

// ∂v̇/∂v and ∂v̇/∂U (= C^v).
inline void vdotJacobian(const Vehicle& vehicle, const Vec3& v, Mat3& dvdot_dv, Mat3& dvdot_dU) {
  const double inv_lambda = 1.0 / vehicle.lambda();
  dvdot_dv = vehicle.Av() * (v(2) * inv_lambda) + vehicle.Bv();
  dvdot_dv.col(2) += vehicle.Av() * v * inv_lambda;
  dvdot_dU = vehicle.Cv();
}

// Voltages that produce v̇ at v: U = (c1 Σᵀ)⁻¹ [K v̇ − (m/Λ)(v2 v3, −v1 v3, 0) + c2 ΣᵀΣ v].
inline Vec3 inverseDynamics(const Vehicle& vehicle, const Vec3& v, const Vec3& vdot_value) {
  const VehicleParams& p = vehicle.params();
  const double gyro = p.mass / vehicle.lambda();
  const Vec3 gyroscopic(gyro * v(1) * v(2), -gyro * v(0) * v(2), 0.0);
  return vehicle.sigmaTransposeInverse() *
         (vehicle.kinetic() * vdot_value - gyroscopic + p.motor_c2 * (vehicle.sigmaGram() * v)) /
         p.motor_c1;
}

// ---- Normal reactions (docs/model.md §4, Statement 1) ----

// f(v) = (A^N v) v3/Λ + B^N v + D^N g: the reactions at U = 0.
inline Vec3 reactionOffset(const Vehicle& vehicle, const Vec3& v) {
  return vehicle.AN() * v * (v(2) / vehicle.lambda()) + vehicle.BN() * v +
         vehicle.DN() * vehicle.params().gravity;
}

// N(v, U) = f(v) + C^N U
inline Vec3 reactions(const Vehicle& vehicle, const Vec3& v, const Vec3& U) {
  return reactionOffset(vehicle, v) + vehicle.CN() * U;
}

// ∂f/∂v (= ∂N/∂v); row i is (a_iᵀv/Λ) e_3ᵀ + (v3/Λ) a_iᵀ + b_iᵀ.
inline Mat3 reactionOffsetJacobian(const Vehicle& vehicle, const Vec3& v) {
  const double inv_lambda = 1.0 / vehicle.lambda();
  Mat3 d = vehicle.AN() * (v(2) * inv_lambda) + vehicle.BN();
  d.col(2) += vehicle.AN() * v * inv_lambda;
  return d;
}

// N with ∂N/∂v and ∂N/∂U (= C^N).
inline Vec3 reactionsWithJacobian(const Vehicle& vehicle, const Vec3& v, const Vec3& U,
                                  Mat3& dN_dv, Mat3& dN_dU) {
  dN_dv = reactionOffsetJacobian(vehicle, v);
  dN_dU = vehicle.CN();
  return reactions(vehicle, v, U);
}

// Hessian of f_i (constant): (1/Λ)[[0,0,a_i1],[0,0,a_i2],[a_i1,a_i2,2a_i3]] (paper's A^df).
inline Mat3 reactionOffsetHessian(const Vehicle& vehicle, int wheel) {
  const Eigen::RowVector3d a = vehicle.AN().row(wheel);
  Mat3 H;
  H << 0, 0, a(0), 0, 0, a(1), a(0), a(1), 2 * a(2);
  return H / vehicle.lambda();
}

// ---- Traction along the roller axes (docs/model.md §4) ----

// F_i = (c1 U_i − c2 χ̇_i − λ² χ̈_i) / (R sin γ_i)
inline Vec3 traction(const Vehicle& vehicle, const Vec3& v, const Vec3& U) {
  const VehicleParams& p = vehicle.params();
  const Vec3 chi_rate = vehicle.sigma() * v;
  const Vec3 chi_accel = vehicle.sigma() * vdot(vehicle, v, U);
  return ((p.motor_c1 * U - p.motor_c2 * chi_rate - p.wheel_spin_inertia * chi_accel).array() *
          vehicle.rollerScale().array())
      .matrix();
}

// F with ∂F/∂v and ∂F/∂U.
inline Vec3 tractionWithJacobian(const Vehicle& vehicle, const Vec3& v, const Vec3& U,
                                 Mat3& dF_dv, Mat3& dF_dU) {
  const VehicleParams& p = vehicle.params();
  Mat3 dvdot_dv, dvdot_dU;
  vdotJacobian(vehicle, v, dvdot_dv, dvdot_dU);
  const auto scale = vehicle.rollerScale().asDiagonal();
  dF_dv = scale * (-p.motor_c2 * vehicle.sigma() - p.wheel_spin_inertia * vehicle.sigma() * dvdot_dv);
  dF_dU = scale * (p.motor_c1 * Mat3::Identity() - p.wheel_spin_inertia * vehicle.sigma() * dvdot_dU);
  return traction(vehicle, v, U);
}

}  // namespace omniplan
