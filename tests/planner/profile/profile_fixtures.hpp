#pragma once
// Shared by the profile tests: the paper's vehicle, a limits shorthand and an S-curve path.
#include <cmath>
#include <optional>
#include <vector>

#include "omniplan/profile/path_profile.hpp"

namespace omniplan::test {

inline const Vehicle& paperVehicle() {
  static const Vehicle vehicle(paperSymmetricParams());
  return vehicle;
}

inline ProfileLimits limitsWith(double voltage, double margin,
                                std::optional<double> friction = {}) {
  ProfileLimits limits;
  limits.voltage_limit = voltage;
  limits.reaction_margin = margin;
  limits.friction = friction;
  return limits;
}

// An S-shaped path with a turning heading: x = t, y = 0.4 sin(πt), θ = 0.6 sin(πt/2), t ∈ [0, 2].
inline std::vector<Vec3> sCurvePoses(int n) {
  std::vector<Vec3> poses;
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * k / (n - 1);
    poses.emplace_back(t, 0.4 * std::sin(M_PI * t), 0.6 * std::sin(0.5 * M_PI * t));
  }
  return poses;
}

}  // namespace omniplan::test
