#pragma once
// Minimum-time laps on a circle with the heading locked to the tangent, by the collocation
// refinement with its path-constraint hook: the cross-check of the phase-plane lap profiles
// (circle_profile.hpp) by an independent optimiser.
#include "omniplan/collocation/collocation.hpp"

namespace omniplan {

struct CircleLapOptions {
  double radius = 1.0;  // R_traj [m]; counterclockwise, θ = orbit angle (circle_profile.hpp)
  double laps = 1.0;
  MapLimits limits;              // U_max, ε, μ
  RefinementOptions refinement;  // intervals, condition, …; tangent_circle_radius is set here
};

// Rest-to-rest laps from S = (R, 0), θ = 0, around the circle centred at the origin.
RefinementResult refineCircleLaps(const Vehicle& vehicle, const CircleLapOptions& options);

// The map the laps are planned and verified on: no obstacles, bounds R + 1 m around the circle,
// goal back at the start after `laps` laps, at rest.
Map circleLapMap(const Vehicle& vehicle, const CircleLapOptions& options);

}  // namespace omniplan
