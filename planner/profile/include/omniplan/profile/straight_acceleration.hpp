#pragma once
// The largest acceleration from rest that the vehicle can hold along every direction of travel
// without turning (docs/design.md §1.2.1): v̇ = (a cos ψ, a sin ψ, 0) in the platform frame,
// within the rows of a ProfileConstraintSet (N_i ≥ ε, |U_i| ≤ U_max and, with μ, |F_i| ≤ μN_i).
#include <string>

#include "omniplan/profile/path_profile.hpp"

namespace omniplan {

struct StraightAccelerationOptions {
  int directions = 360;  // ψ sampled evenly over [0, 2π) before the refinement (≥ 8)
  // Sampled local minima within this relative distance of the lowest are refined too: the
  // lowest sample need not lie next to the lowest minimum.
  double refine_within = 1e-3;
};

struct StraightAcceleration {
  // kNoProfile: 0 is not admissible at rest (the vehicle cannot stand: `message`), or no row
  // bounds the acceleration (no voltage limit and no height of S).
  ProfileStatus status = ProfileStatus::kNoProfile;
  std::string message;
  double max_acceleration = 0;  // a* = min over ψ of ā(ψ) [m/s²]
  double worst_direction = 0;  // ψ* ∈ [0, 2π) where it binds [rad], from the platform's ξ axis
  int binding = -1;            // the row of the constraint set that binds there
  std::string binding_name;    // its name ("N2 >= eps", "U1 <= Umax", ...)
};

// The admissible s̈ interval at ṡ = 0 of a straight path at heading θ = 0 along ψ (s the arc
// length, so s̈ is the acceleration of S in m/s²). Its upper end is ā(ψ).
AccelInterval straightIntervalAtRest(const ProfileConstraintSet& constraints, double direction);

// a* = min_ψ ā(ψ): ā sampled at `directions` ψ, then golden-section search between the
// neighbours of each low sampled local minimum. Each row's bound is d_k / (−a_k(ψ)) with a_k
// sinusoidal in ψ (the rows are linear in v̇ at rest), smooth near its minimum, so the refined
// value is exact to round-off unless two rows' minima nearly tie one step apart (then within
// 1 − cos(π / directions) relative, 4e-5 at 360).
StraightAcceleration maxStraightAcceleration(const Vehicle& vehicle, const ProfileLimits& limits,
                                             const StraightAccelerationOptions& options = {});

}  // namespace omniplan
