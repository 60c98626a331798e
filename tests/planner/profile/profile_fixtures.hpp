#pragma once
// Shared by the profile tests: the paper's vehicle and a limits shorthand.
#include <optional>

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

}  // namespace omniplan::test
