#pragma once
// Sufficient ("concise") no-overturn conditions, Theorems 2–4: balls ‖U‖ < r in voltage space
// that lie inside the Theorem 1 polytope. A negative radius means no U is certified.
#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

// Theorem 2: r_2(v) = min_i f_i^ε(v) / ‖c_i‖, with f_i^ε = f_i − ε. Tight in direction.
double theorem2Radius(const Vehicle& vehicle, const Vec3& v, double margin);

// Proposition 1: V_i(v_S, ω) = min{ f_i^ε(v) : v1² + v2² = v_S², v3 = Λω }.
Vec3 theorem3WheelMinima(const Vehicle& vehicle, double speed, double yaw_rate, double margin);
// Theorem 3: r_3 = min_i V_i / ‖c_i‖, from the speed v_S = |(v1, v2)| and ω = θ̇ only.
double theorem3Radius(const Vehicle& vehicle, double speed, double yaw_rate, double margin);

// Theorem 4: r_4(H) = min_i H_i(H) / ‖c_i‖, H_i(H) = min{ f_i^ε(v) : ½ vᵀK v = H }, solved
// exactly (Proposition 2) for any vehicle, hard case included. The whitened eigen-decompositions
// depend only on the vehicle and are computed once here; radius() allocates nothing.
class Theorem4Bound {
 public:
  explicit Theorem4Bound(const Vehicle& vehicle);
  // H_i(H) − per wheel, for kinetic energy H ≥ 0.
  Vec3 wheelMinima(double energy, double margin) const;
  double radius(double energy, double margin) const;
  // A minimiser v* of f_i on the energy ellipsoid (for tests and diagnostics).
  Vec3 minimizer(int wheel, double energy) const;

 private:
  struct Wheel {
    Mat3 eigenvectors;  // of the whitened Hessian L⁻¹ H_i L⁻ᵀ, ascending eigenvalues
    Vec3 eigenvalues;
    Vec3 gradient;      // Qᵀ L⁻¹ b_i: the linear term in eigen-coordinates
    double offset;      // d_i g
  };
  double wheelMinimum(const Wheel& w, double rho, Vec3* w_opt) const;
  const Vehicle* vehicle_;
  Mat3 whiten_back_;  // L⁻ᵀ: v = L⁻ᵀ w
  Wheel wheels_[3];
};

// ---- Closed forms for the symmetric vehicle (spec §6), kept separate for tests ----
namespace symmetric {
// Coefficient k = (2mhR + 3λ²) / (ρ(2mR² + 3λ²)) of the symmetric vehicle.
double reactionGain(const VehicleParams& p);
// N from the symmetric closed form (spec §6).
Vec3 reactions(const VehicleParams& p, const Vec3& v, const Vec3& U);
// ‖c_i‖ = k c1 sqrt(2/3).
double controlRowNorm(const VehicleParams& p);
// Corollary 3: V_i = mg/3 − ε − (k/R) v_S sqrt(λ⁴ω² + c2²), the same for every wheel.
double theorem3WheelMinimum(const VehicleParams& p, double speed, double yaw_rate, double margin);
// Corollary 4: H_i(H) with both regimes, switch at H* (also returned by energySwitch()).
double theorem4WheelMinimum(const VehicleParams& p, double energy, double margin);
double energySwitch(const VehicleParams& p);  // H*
}  // namespace symmetric

}  // namespace omniplan
