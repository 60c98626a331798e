#pragma once
// Independent evaluations of the wheel reactions from the momentum theorems (docs/model.md §4),
// for checking reactions(), traction() and the conditions built on them (header-only).
//
// N solves Statement 1's 3×3 system A N = r assembled here from the geometry (a_i, b_i, β_i),
// not from the vehicle's precomputed A^N, B^N, C^N, D^N; v̇ comes from vdot() (checked against
// the docs/model.md §9 reference vector).
#include <Eigen/LU>
#include <cmath>

#include "omniplan/dynamics/model.hpp"

namespace omniplan::test {

// N from A N = r (paper (2.11)–(2.16)).
inline Vec3 reactionsFromMomentumTheorems(const Vehicle& vehicle, const Vec3& v, const Vec3& U) {
  const VehicleParams& p = vehicle.params();
  const double Lambda = vehicle.lambda(), yaw_rate = v(2) / Lambda;  // θ̇ = v3/Λ
  const Vec3 v_dot = vdot(vehicle, v, U);
  const Vec3 chi_rate = vehicle.sigma() * v, chi_accel = vehicle.sigma() * v_dot;
  Mat3 A;
  A.row(0).setOnes();
  A.row(1) = vehicle.contactEta().transpose();
  A.row(2) = -vehicle.contactXi().transpose();
  double spin_2 = 0,
         spin_3 = 0;  // Σ_i (χ̈_i cos β_i − χ̇_i θ̇ sin β_i), Σ_i (χ̈_i sin β_i + χ̇_i θ̇ cos β_i)
  for (int i = 0; i < 3; ++i) {
    const double cb = std::cos(p.wheels[i].axle_angle), sb = std::sin(p.wheels[i].axle_angle);
    spin_2 += chi_accel(i) * cb - chi_rate(i) * yaw_rate * sb;
    spin_3 += chi_accel(i) * sb + chi_rate(i) * yaw_rate * cb;
  }
  const Vec3 r(
      p.mass * p.gravity,
      -p.com_height * p.mass * (v_dot(1) + v(0) * yaw_rate) - p.wheel_spin_inertia * spin_2,
      p.com_height * p.mass * (v_dot(0) - v(1) * yaw_rate) - p.wheel_spin_inertia * spin_3);
  return A.lu().solve(r);
}

// Resultant of the horizontal wheel reactions F_i r_i (r_i the roller axis, φ_i = β_i + γ_i):
// (force along ξ, force along η, vertical moment about S).
inline Vec3 horizontalResultant(const Vehicle& vehicle, const Vec3& F) {
  const VehicleParams& p = vehicle.params();
  Vec3 resultant = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    const double phi = p.wheels[i].axle_angle + p.wheels[i].roller_angle;
    const double fx = F(i) * std::cos(phi), fy = F(i) * std::sin(phi);
    resultant += Vec3(fx, fy, vehicle.contactXi()(i) * fy - vehicle.contactEta()(i) * fx);
  }
  return resultant;
}

// What the horizontal resultant must be by the momentum theorems: m a_S in the platform frame
// (v̇1 − v2 θ̇, v̇2 + v1 θ̇) and Λ² θ̈ = Λ v̇3 about the vertical through S.
inline Vec3 requiredHorizontalResultant(const Vehicle& vehicle, const Vec3& v, const Vec3& U) {
  const VehicleParams& p = vehicle.params();
  const double Lambda = vehicle.lambda(), yaw_rate = v(2) / Lambda;
  const Vec3 v_dot = vdot(vehicle, v, U);
  return Vec3(p.mass * (v_dot(0) - v(1) * yaw_rate), p.mass * (v_dot(1) + v(0) * yaw_rate),
              Lambda * v_dot(2));
}

}  // namespace omniplan::test
