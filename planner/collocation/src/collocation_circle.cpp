// Tangent-heading circle laps by collocation (the cross-check of the lap profiles).
#include "omniplan/collocation/collocation_circle.hpp"

#include <cmath>
#include <memory>

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"

namespace omniplan {

Map circleLapMap(const Vehicle& vehicle, const CircleLapOptions& options) {
  if (!(options.radius > 0)) throw InputError("circle.radius", "must be > 0");
  if (!(options.laps > 0)) throw InputError("circle.laps", "must be > 0");
  const double R = options.radius;
  Map map;
  map.name = "circle-laps";
  map.vehicle = std::make_shared<const Vehicle>(vehicle.params());
  const double reach = R + 1.0 + vehicle.params().footprint_radius;
  map.bounds_min = Eigen::Vector2d(-reach, -reach);
  map.bounds_max = Eigen::Vector2d(reach, reach);
  map.start = {R, 0.0, 0.0, Vec3::Zero()};
  const double turn = 2 * kPi * options.laps;
  map.goal.x = R * std::cos(turn);
  map.goal.y = R * std::sin(turn);
  map.goal.theta = turn;
  map.goal.position_tolerance = 0.02;
  map.goal.theta_tolerance = 0.02;
  map.goal.stop = true;
  map.limits = options.limits;
  return map;
}

RefinementResult refineCircleLaps(const Vehicle& vehicle, const CircleLapOptions& options) {
  const Map map = circleLapMap(vehicle, options);
  const double R = options.radius, turn = 2 * kPi * options.laps;
  // A slow smoothstep run round the laps, exact on the circle, voltages by inverse dynamics.
  const double duration = 4.0 * turn * std::sqrt(R) + 2.0;
  Trajectory initial;
  initial.map = map.name;
  initial.vehicle = vehicle.params();
  initial.stage = "guess";
  initial.control_interpolation = ControlInterpolation::Linear;
  const int knots = 401;
  for (int k = 0; k < knots; ++k) {
    const double s = double(k) / (knots - 1);
    const double phi = turn * (3 * s * s - 2 * s * s * s);
    const double rate = turn * (6 * s - 6 * s * s) / duration;
    const double accel = turn * (6 - 12 * s) / (duration * duration);
    const Vec3 v(0.0, R * rate, vehicle.lambda() * rate);
    const Vec3 v_dot(0.0, R * accel, vehicle.lambda() * accel);
    PlanarState z;
    z << R * std::cos(phi), R * std::sin(phi), phi, v;
    initial.t.push_back(s * duration);
    initial.states.push_back(z);
    initial.controls.push_back(inverseDynamics(vehicle, v, v_dot));
  }
  RefinementOptions refinement = options.refinement;
  refinement.tangent_circle_radius = R;
  // The guess as it is: its course already winds up to the goal's (a retimed route back to the
  // start would turn the short way, not round the laps).
  refinement.initial_guess = InitialGuessKind::Resampled;
  return refineTrajectory(map, initial, refinement);
}

}  // namespace omniplan
