// First guesses of the refinement: the initial trajectory resampled, or its route retimed.
#include "initial_guess.hpp"

#include <algorithm>
#include <cmath>

#include "mesh.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/model.hpp"
#include "route_shortcut.hpp"

namespace omniplan {
namespace {

// θ made continuous along the trajectory (no 2π jumps between samples).
std::vector<PlanarState> unwrapCourse(const std::vector<PlanarState>& states) {
  std::vector<PlanarState> out = states;
  for (std::size_t i = 1; i < out.size(); ++i) {
    const double jump = out[i](2) - out[i - 1](2);
    out[i](2) -= 2 * kPi * std::round(jump / (2 * kPi));
  }
  return out;
}

// The initial trajectory sampled at the collocation points of a uniform mesh.
CollocationGuess resample(const Map& map, const Trajectory& initial, int intervals) {
  const std::vector<PlanarState> states = unwrapCourse(initial.states);
  const std::vector<double>& t = initial.t;
  const double t0 = t.front(), duration = initial.duration();
  const std::vector<double> s = pointTimes(std::vector<double>(intervals, 1.0 / intervals));
  const bool hold = initial.control_interpolation == ControlInterpolation::ZeroOrderHold;
  const double U_max = map.limits.voltage;
  CollocationGuess guess;
  guess.duration = duration;
  guess.points.resize(s.size());
  for (std::size_t p = 0; p < s.size(); ++p) {
    const double time = t0 + s[p] * duration;
    const std::size_t k = segmentOf(t, time);
    const double a = std::clamp((time - t[k]) / (t[k + 1] - t[k]), 0.0, 1.0);
    CollocationPoint& z = guess.points[p];
    z.head<6>() = (1 - a) * states[k] + a * states[k + 1];
    Vec3 U;
    if (hold)
      U = initial.controls[std::min(k, initial.controls.size() - 1)];
    else
      U = (1 - a) * initial.controls[k] +
          a * initial.controls[std::min(k + 1, initial.controls.size() - 1)];
    z.tail<3>() = U.cwiseMax(-U_max).cwiseMin(U_max);
  }
  guess.points.front().head<6>() << map.start.x, map.start.y, map.start.theta, map.start.v;
  return guess;
}

// The initial trajectory's path retimed: positions along its arc length with a rest-to-rest
// smoothstep r(s) = 3s² − 2s³ over `duration`, the course turned by the same r from the start's to
// `goal_course`, pseudovelocities from those, voltages by inverse dynamics (clamped to U_max).
// OMPL's own timing and headings are exploratory (pauses, spins); this keeps only its route.
CollocationGuess retime(const Map& map, const Trajectory& initial, int intervals, double duration,
                        double goal_course) {
  const Vehicle& vehicle = *map.vehicle;
  std::vector<double> arc{0.0};
  for (std::size_t j = 1; j < initial.states.size(); ++j)
    arc.push_back(arc.back() +
                  (initial.states[j].head<2>() - initial.states[j - 1].head<2>()).norm());
  const double length = arc.back();
  const std::vector<double> s = pointTimes(std::vector<double>(intervals, 1.0 / intervals));
  const double theta0 = map.start.theta;
  CollocationGuess guess;
  guess.duration = duration;
  guess.points.resize(s.size());
  for (std::size_t p = 0; p < s.size(); ++p) {
    const double r = 3 * s[p] * s[p] - 2 * s[p] * s[p] * s[p];
    const double r_dot = (6 * s[p] - 6 * s[p] * s[p]) / duration;
    Eigen::Vector2d position = initial.states.front().head<2>(),
                    direction = Eigen::Vector2d::Zero();
    if (length > 1e-9) {
      const double sigma = r * length;
      const std::size_t j = segmentOf(arc, sigma);
      const double a = arc[j + 1] > arc[j]
                           ? std::clamp((sigma - arc[j]) / (arc[j + 1] - arc[j]), 0.0, 1.0)
                           : 0.0;
      const Eigen::Vector2d pa = initial.states[j].head<2>(), pb = initial.states[j + 1].head<2>();
      position = (1 - a) * pa + a * pb;
      if ((pb - pa).norm() > 0) direction = (pb - pa).normalized();
    }
    const double theta = theta0 + r * (goal_course - theta0);
    const Eigen::Vector2d world_velocity = direction * length * r_dot;
    const double c = std::cos(theta), sn = std::sin(theta);
    CollocationPoint& z = guess.points[p];
    z << position, theta, world_velocity(0) * c + world_velocity(1) * sn,
        -world_velocity(0) * sn + world_velocity(1) * c,
        vehicle.lambda() * r_dot * (goal_course - theta0), 0.0, 0.0, 0.0;
  }
  // Voltages from v̇ by finite differences over the points.
  const double U_max = map.limits.voltage;
  for (std::size_t p = 0; p < s.size(); ++p) {
    const std::size_t a = p == 0 ? 0 : p - 1, b = std::min(p + 1, s.size() - 1);
    const Vec3 v = guess.points[p].segment<3>(3);
    const Vec3 v_dot = (guess.points[b].segment<3>(3) - guess.points[a].segment<3>(3)) /
                       ((s[b] - s[a]) * duration);
    guess.points[p].tail<3>() = inverseDynamics(vehicle, v, v_dot).cwiseMax(-U_max).cwiseMin(U_max);
  }
  guess.points.front().head<6>() << map.start.x, map.start.y, map.start.theta, map.start.v;
  return guess;
}

}  // namespace

FirstGuess firstGuess(const Map& map, const Trajectory& initial, const RefinementOptions& options) {
  auto nearestCourse = [&](double course) {  // the goal course's representative nearest `course`
    return map.goal.theta + 2 * kPi * std::round((course - map.goal.theta) / (2 * kPi));
  };
  FirstGuess first;
  if (options.initial_guess == InitialGuessKind::Resampled) {
    first.guess = resample(map, initial, options.intervals);
    first.goal_course = nearestCourse(first.guess.points.back()(2));
    return first;
  }
  first.goal_course = nearestCourse(map.start.theta);
  const Trajectory route =
      options.initial_guess == InitialGuessKind::Shortcut ? shortcutRoute(map, initial) : initial;
  double length = 0;
  for (std::size_t j = 1; j < route.states.size(); ++j)
    length += (route.states[j].head<2>() - route.states[j - 1].head<2>()).norm();
  // A deliberately slow start: the bang-bang time of the route at 1 m/s², at least 1 s.
  const double duration = std::max(1.0, 2 * std::sqrt(length / 1.0));
  first.guess = retime(map, route, options.intervals, duration, first.goal_course);
  return first;
}

}  // namespace omniplan
