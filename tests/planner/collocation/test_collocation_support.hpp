#pragma once
// Maps and initial guesses built in code for the collocation tests (header-only).
#include <cmath>
#include <memory>

#include "collocation_problem.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"
#include "omniplan/dynamics/model.hpp"

namespace omniplan::test {

// The paper vehicle on a 7 m × 4 m map, start at rest at the origin, goal (4, 0, 0.5) at rest.
// With obstacles: one circle, one box and one triangle, all away from the straight line.
inline Map collocationTestMap(bool obstacles, bool friction) {
  Map map;
  map.name = "collocation-test";
  map.vehicle = std::make_shared<const Vehicle>(paperSymmetricParams());
  map.bounds_min = Eigen::Vector2d(-1.0, -2.0);
  map.bounds_max = Eigen::Vector2d(6.0, 2.0);
  if (obstacles) {
    map.circles.push_back({Eigen::Vector2d(2.0, 1.2), 0.3});
    BoxObstacle box;
    box.min = Eigen::Vector2d(1.0, -1.6);
    box.max = Eigen::Vector2d(1.6, -0.9);
    map.boxes.push_back(box);
    PolygonObstacle triangle;
    triangle.vertices = {Eigen::Vector2d(3.0, -1.5), Eigen::Vector2d(3.8, -1.5),
                         Eigen::Vector2d(3.4, -0.8)};
    map.polygons.push_back(triangle);
  }
  map.start = {0.0, 0.0, 0.0, Vec3::Zero()};
  map.goal.x = 4.0;
  map.goal.y = 0.0;
  map.goal.theta = 0.5;
  map.limits.voltage = 48;  // high enough that reactions, not voltages, limit the motion
  map.limits.reaction_margin = 1.0;
  if (friction) map.limits.friction = 0.8;
  return map;
}

// State (x, y, θ, v) and inverse-dynamics voltages of a rest-to-rest straight move from the map's
// start to its goal with the smoothstep profile r(s) = 3s² − 2s³, s = t / duration.
inline CollocationPoint straightMovePoint(const Map& map, double duration, double s) {
  const Eigen::Vector2d a(map.start.x, map.start.y), b(map.goal.x, map.goal.y);
  const double th0 = map.start.theta, th1 = map.goal.theta;
  const double r = 3 * s * s - 2 * s * s * s, dr = (6 * s - 6 * s * s) / duration,
               ddr = (6 - 12 * s) / (duration * duration);
  const double theta = th0 + r * (th1 - th0), omega = dr * (th1 - th0),
               omega_dot = ddr * (th1 - th0);
  const Eigen::Vector2d vel = dr * (b - a), acc = ddr * (b - a);
  const double c = std::cos(theta), sn = std::sin(theta);
  const double lambda = map.vehicle->lambda();
  const Vec3 v(vel(0) * c + vel(1) * sn, -vel(0) * sn + vel(1) * c, lambda * omega);
  // Body-frame components: d/dt (Rᵀ vel) = Rᵀ acc − ω J Rᵀ vel.
  const Vec3 v_dot(acc(0) * c + acc(1) * sn + omega * v(1),
                   -acc(0) * sn + acc(1) * c - omega * v(0), lambda * omega_dot);
  CollocationPoint z;
  z << a + r * (b - a), theta, v, inverseDynamics(*map.vehicle, v, v_dot);
  return z;
}

// Collocation guess (2K + 1 points) of the straight move.
inline CollocationGuess straightGuess(const Map& map, int intervals, double duration) {
  CollocationGuess guess;
  guess.duration = duration;
  const int points = 2 * intervals + 1;
  for (int p = 0; p < points; ++p)
    guess.points.push_back(straightMovePoint(map, duration, double(p) / (points - 1)));
  return guess;
}

// An empty zero-order-hold "kinodynamic" trajectory on the map (as OMPL would hand over).
inline Trajectory kinodynamicTrajectoryOn(const Map& map) {
  Trajectory tr;
  tr.map = map.name;
  tr.vehicle = map.vehicle->params();
  tr.stage = "kinodynamic";
  tr.control_interpolation = ControlInterpolation::ZeroOrderHold;
  tr.reaction_margin = map.limits.reaction_margin;
  tr.voltage_limit = map.limits.voltage;
  tr.planner = "test";
  return tr;
}

// A slow zero-order-hold "kinodynamic" trajectory of the straight move (as OMPL would hand over).
inline Trajectory straightInitialTrajectory(const Map& map, double duration, int knots) {
  Trajectory tr = kinodynamicTrajectoryOn(map);
  for (int k = 0; k < knots; ++k) {
    const double s = double(k) / (knots - 1);
    const CollocationPoint z = straightMovePoint(map, duration, s);
    tr.t.push_back(s * duration);
    tr.states.push_back(z.head<6>());
    tr.controls.push_back(z.tail<3>());
    tr.reactions.push_back(reactions(*map.vehicle, Vec3(z.segment<3>(3)), Vec3(z.tail<3>())));
  }
  return tr;
}

}  // namespace omniplan::test
