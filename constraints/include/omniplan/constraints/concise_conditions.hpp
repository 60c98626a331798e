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
// A minimiser of f_i on the speed circle { v1² + v2² = v_S², v3 = Λω } (for tests and diagnostics).
Vec3 theorem3Minimizer(const Vehicle& vehicle, int wheel, double speed, double yaw_rate);

// Building block of Theorem 4: the global minimum of q(z) = ½ Σ λ_j z_j² + βᵀz on the sphere
// ‖z‖ = ρ, in eigen-coordinates (λ ascending). The minimiser is z_j = −β_j / (λ_j + μ) with
// μ ≥ −λ_1 and Σ β_j² / (λ_j + μ)² = ρ² (secular equation, solved by safeguarded Newton on
// 1/‖z‖ − 1/ρ in t = μ + λ_1, Moré–Sorensen); in the hard case (β ≈ 0 on the lowest eigenspace,
// a repeated λ_1 included, and the remaining components too short) μ = −λ_1 and the lowest
// eigenvector fills ‖z‖ up to ρ. Allocation-free; 3–4 Newton steps in the generic case.
struct SphereMinimum {
  Vec3 z;             // a global minimiser, ‖z‖ = ρ (z = 0 for ρ = 0)
  double value;       // q(z)
  double multiplier;  // μ (+∞ for ρ = 0)
};
SphereMinimum minimizeOnSphere(const Vec3& ascending_eigenvalues, const Vec3& linear,
                               double radius);

// Theorem 4: r_4(H) = min_i H_i(H) / ‖c_i‖, H_i(H) = min{ f_i^ε(v) : ½ vᵀK v = H }, solved
// exactly (Proposition 2) for any vehicle, hard case included: with K = L Lᵀ and w = Lᵀv the
// ellipsoid becomes the sphere ‖w‖ = ρ = √(2H), and f_i = ½ wᵀ G_i w + (L⁻¹ b_i)ᵀ w + d_i g with
// G_i = L⁻¹ A^df_i L⁻ᵀ; in the eigenbasis of G_i this is minimizeOnSphere. The eigen-
// decompositions depend only on the vehicle and are computed once in the constructor; the
// queries allocate nothing. The vehicle must outlive the bound.
class Theorem4Bound {
 public:
  explicit Theorem4Bound(const Vehicle& vehicle);
  const Vehicle& vehicle() const { return *vehicle_; }

  // H_i(H) per wheel, for kinetic energy H ≥ 0 (H = 0: f_i^ε(0) = d_i g − ε; H < 0: NaN).
  Vec3 wheelMinima(double energy, double margin) const;
  // Also dH_i/dH = −μ_i (envelope theorem with the Lagrangian f + μ(½vᵀKv − H)); H > 0.
  Vec3 wheelMinima(double energy, double margin, Vec3& d_denergy) const;
  double radius(double energy, double margin) const;
  // A global minimiser v* of f_i on the energy ellipsoid (in the hard case one of the two).
  Vec3 minimizer(int wheel, double energy) const;

 private:
  struct Wheel {
    Mat3 eigenvectors;  // Q: of the whitened Hessian G_i = L⁻¹ A^df_i L⁻ᵀ, ascending eigenvalues
    Vec3 eigenvalues;  // λ_j
    Vec3 gradient;     // β = Qᵀ L⁻¹ b_i: the linear term in eigen-coordinates
    double offset;     // d_i g
  };
  const Vehicle* vehicle_;
  Mat3 whiten_back_;  // L⁻ᵀ: v = L⁻ᵀ w
  Wheel wheels_[3];
};

// ---- Closed forms for the symmetric vehicle (docs/model.md §6), kept separate for tests ----
// They assume the symmetric geometry (Δ = 0, equal δ_i = ρ, α_i = β_i = −π/6, π/2, 7π/6,
// γ_i = π/2); only the scalar parameters of `p` are used.
namespace symmetric {
// Coefficient k = (2mhR + 3λ²) / (ρ(2mR² + 3λ²)) of the symmetric vehicle.
double reactionGain(const VehicleParams& p);
// N from the symmetric closed form (docs/model.md §6).
Vec3 reactions(const VehicleParams& p, const Vec3& v, const Vec3& U);
// ‖c_i‖ = k c1 sqrt(2/3).
double controlRowNorm(const VehicleParams& p);
// Corollary 3: V_i = mg/3 − ε − (k/R) v_S sqrt(λ⁴ω² + c2²), the same for every wheel.
double theorem3WheelMinimum(const VehicleParams& p, double speed, double yaw_rate, double margin);
// Corollary 4: H_i(H) with both regimes, switch at H* (also returned by energySwitch()).
double theorem4WheelMinimum(const VehicleParams& p, double energy, double margin);
double energySwitch(const VehicleParams& p);  // H* = c2²(Λ²R² + 3λ²ρ²) / (2λ⁴R²)
}  // namespace symmetric

}  // namespace omniplan
