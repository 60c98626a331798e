#pragma once
// Random but physically sensible vehicles and states for property tests (header-only, usable by
// every test folder: #include "test_support/random_vehicle.hpp").
//
// The contact points are spread around S (non-collinear, S inside the triangle unless asked
// otherwise); the roller angles are ordinary (π/2), Mecanum (±π/4) or anything in between; Δ is
// nonzero unless asked otherwise. Invalid draws (singular Σ) are drawn again.
#include <Eigen/LU>
#include <cmath>
#include <random>

#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan::test {

enum class RollerKind { Omni, Mecanum, Any };

struct RandomVehicleOptions {
  RollerKind rollers = RollerKind::Any;
  bool com_offset = true;         // Δ ≠ 0
  bool statically_stable = true;  // redraw until every static reaction d_i g > 0
};

inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

inline VehicleParams randomVehicleParams(std::mt19937& rng, const RandomVehicleOptions& o = {}) {
  for (;;) {
    VehicleParams p;
    p.name = "random";
    p.mass = uniform(rng, 1.0, 12.0);
    p.com_height = uniform(rng, 0.05, 0.5);
    p.com_offset = o.com_offset ? uniform(rng, 0.005, 0.05) : 0.0;
    p.wheel_radius = uniform(rng, 0.03, 0.1);
    p.yaw_inertia = uniform(rng, 0.01, 0.3);          // Λ²
    p.wheel_spin_inertia = uniform(rng, 1e-4, 3e-3);  // λ²
    p.motor_c1 = uniform(rng, 0.004, 0.05);
    p.motor_c2 = uniform(rng, 0.0, 1e-3);
    p.gravity = 9.81;
    p.footprint_radius = uniform(rng, 0.1, 0.4);
    const double base[3] = {-M_PI / 6, M_PI / 2, 7 * M_PI / 6};
    for (int i = 0; i < 3; ++i) {
      WheelParams& w = p.wheels[i];
      w.distance = uniform(rng, 0.1, 0.3);
      w.position_angle = base[i] + uniform(rng, -0.35, 0.35);
      w.axle_angle = w.position_angle + uniform(rng, -0.4, 0.4);
      switch (o.rollers) {
        case RollerKind::Omni:
          w.roller_angle = M_PI / 2;
          break;
        case RollerKind::Mecanum:
          w.roller_angle = (rng() % 2 ? 1 : -1) * M_PI / 4;
          break;
        case RollerKind::Any:
          w.roller_angle = uniform(rng, 0.35, M_PI - 0.35);
          break;
      }
    }
    try {
      const Vehicle vehicle(p);
      if (o.statically_stable && !(vehicle.staticMargin() > 0)) continue;
      // Keep Σ well conditioned so finite differences and bounds are meaningful.
      if (std::abs(vehicle.sigma().determinant()) * std::pow(p.wheel_radius, 3) < 1e-3) continue;
      return p;
    } catch (const InputError&) {
    }
  }
}

inline Vehicle randomVehicle(std::mt19937& rng, const RandomVehicleOptions& o = {}) {
  return Vehicle(randomVehicleParams(rng, o));
}

// The symmetric geometry of docs/model.md §6 (Δ = 0, equal δ_i, α_i = β_i = −π/6, π/2, 7π/6, γ_i = π/2)
// with the random scalar parameters of randomVehicleParams.
inline VehicleParams randomSymmetricParams(std::mt19937& rng) {
  RandomVehicleOptions o;
  o.rollers = RollerKind::Omni;
  o.com_offset = false;
  const VehicleParams r = randomVehicleParams(rng, o);
  VehicleParams p = paperSymmetricParams();
  p.mass = r.mass;
  p.com_height = r.com_height;
  p.wheel_radius = r.wheel_radius;
  p.yaw_inertia = r.yaw_inertia;
  p.wheel_spin_inertia = r.wheel_spin_inertia;
  p.motor_c1 = r.motor_c1;
  p.motor_c2 = r.motor_c2;
  for (WheelParams& w : p.wheels) w.distance = r.wheels[0].distance;
  return p;
}

// The roller kind for the k-th vehicle of a test loop: cycles through all three.
inline RandomVehicleOptions cycleOptions(int k) {
  RandomVehicleOptions o;
  o.rollers = k % 3 == 0 ? RollerKind::Omni : k % 3 == 1 ? RollerKind::Mecanum : RollerKind::Any;
  return o;
}

// A state of everyday size: |v1|, |v2| ≤ speed (m/s), |θ̇| ≤ yaw_rate (rad/s), v3 = Λ θ̇.
inline Vec3 randomVelocity(std::mt19937& rng, const Vehicle& vehicle, double speed = 2.0,
                           double yaw_rate = 6.0) {
  return {uniform(rng, -speed, speed), uniform(rng, -speed, speed),
          vehicle.lambda() * uniform(rng, -yaw_rate, yaw_rate)};
}

inline Vec3 randomVoltage(std::mt19937& rng, double limit = 24.0) {
  return {uniform(rng, -limit, limit), uniform(rng, -limit, limit), uniform(rng, -limit, limit)};
}

// A uniformly distributed unit vector.
inline Vec3 randomDirection(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 d(n(rng), n(rng), n(rng));
  return d.norm() > 1e-12 ? Vec3(d / d.norm()) : Vec3(1, 0, 0);
}

}  // namespace omniplan::test
