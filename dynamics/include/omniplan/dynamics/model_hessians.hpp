#pragma once
// Second derivatives of the model (docs/model.md §2–§4) for Lagrangian Hessians: weighted sums
// Σ_c w_c ∇²g_c of the components of the kinematics, of v̇ and of the roller tractions. The
// reactions' (constant) Hessians are reactionOffsetHessian in model.hpp. All fixed-size,
// allocation-free.
#include <cmath>

#include "omniplan/dynamics/types.hpp"
#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

using Mat34 = Eigen::Matrix<double, 3, 4>;
using Mat4 = Eigen::Matrix4d;

// ∂(ẋ, ẏ, θ̇)/∂(θ, v1, v2, v3) of poseRate (model.hpp).
inline Mat34 poseRateJacobian(const Vehicle& vehicle, double theta, const Vec3& v) {
  const double c = std::cos(theta), s = std::sin(theta);
  Mat34 J = Mat34::Zero();
  J(0, 0) = -v(0) * s - v(1) * c;
  J(0, 1) = c;
  J(0, 2) = -s;
  J(1, 0) = v(0) * c - v(1) * s;
  J(1, 1) = s;
  J(1, 2) = c;
  J(2, 3) = 1.0 / vehicle.lambda();
  return J;
}

// Σ_c w_c ∇²(poseRate)_c over (θ, v1, v2, v3). θ̇ = v3/Λ is linear: w(2) does not enter.
inline Mat4 poseRateHessian(double theta, const Vec3& v, const Vec3& w) {
  const double c = std::cos(theta), s = std::sin(theta);
  const double v1 = v(0), v2 = v(1);
  Mat4 H = Mat4::Zero();
  H(0, 0) = w(0) * (-v1 * c + v2 * s) + w(1) * (-v1 * s - v2 * c);
  const double theta_v1 = -w(0) * s + w(1) * c;
  const double theta_v2 = -w(0) * c - w(1) * s;
  H(0, 1) = H(1, 0) = theta_v1;
  H(0, 2) = H(2, 0) = theta_v2;
  return H;
}

// Σ_j w_j ∇²[(A_j·v) v3/Λ]: the constant Hessian of the bilinear terms of v̇ (A = A^v) or of f
// (A = A^N, the paper's A^df); ∂²/∂v_l∂v_n = (A_jl δ_n3 + A_jn δ_l3)/Λ.
inline Mat3 bilinearHessian(const Mat3& A, const Vec3& weights, double lambda) {
  const Eigen::RowVector3d a = weights.transpose() * A / lambda;
  Mat3 H;
  H << 0, 0, a(0), 0, 0, a(1), a(0), a(1), 2 * a(2);
  return H;
}

// Σ_j w_j ∇²_vv v̇_j (constant). v̇ is linear in U: every other second derivative is 0.
inline Mat3 vdotHessian(const Vehicle& vehicle, const Vec3& weights) {
  return bilinearHessian(vehicle.Av(), weights, vehicle.lambda());
}

// Σ_i w_i ∇²_vv F_i of the roller tractions F_i = (c1 U_i − c2 χ̇_i − λ² χ̈_i)/(R sin γ_i)
// (constant; the U parts are linear): only χ̈ = Σ v̇ is nonlinear, so this is Σ_j ω_j ∇²v̇_j
// with ω = −λ² Σᵀ (w ∘ scale).
inline Mat3 tractionHessian(const Vehicle& vehicle, const Vec3& weights) {
  const Vec3 omega = -vehicle.params().wheel_spin_inertia *
                     (vehicle.sigma().transpose() * weights.cwiseProduct(vehicle.rollerScale()));
  return vdotHessian(vehicle, omega);
}

}  // namespace omniplan
