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

// The initial trajectory sampled at the collocation points of the mesh `fractions`.
CollocationGuess resample(const Map& map, const Trajectory& initial,
                          const std::vector<double>& fractions) {
  const std::vector<PlanarState> states = unwrapCourse(initial.states);
  const std::vector<double>& t = initial.t;
  const double t0 = t.front(), duration = initial.duration();
  const std::vector<double> s = pointTimes(fractions);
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
                        double goal_course, double theta0) {
  const Vehicle& vehicle = *map.vehicle;
  std::vector<double> arc{0.0};
  for (std::size_t j = 1; j < initial.states.size(); ++j)
    arc.push_back(arc.back() +
                  (initial.states[j].head<2>() - initial.states[j - 1].head<2>()).norm());
  const double length = arc.back();
  const std::vector<double> s = pointTimes(std::vector<double>(intervals, 1.0 / intervals));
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
  return guess;
}

// The route's length.
double routeLength(const Trajectory& route) {
  double length = 0;
  for (std::size_t j = 1; j < route.states.size(); ++j)
    length += (route.states[j].head<2>() - route.states[j - 1].head<2>()).norm();
  return length;
}

// A deliberately slow first guess for a route: its bang-bang time at 1 m/s², at least 1 s.
double slowDuration(double length) {
  return std::max(1.0, 2 * std::sqrt(length / 1.0));
}

// Passage time of each waypoint in `initial`: its waypoint_times, else the closest knot to each
// waypoint in order.
std::vector<double> passageTimes(const Map& map, const Trajectory& initial) {
  if (initial.waypoint_times.size() == map.waypoints.size()) return initial.waypoint_times;
  std::vector<double> times;
  std::size_t from = 0;
  for (const MapWaypoint& w : map.waypoints) {
    std::size_t best = from;
    for (std::size_t j = from; j < initial.states.size(); ++j)
      if ((initial.states[j].head<2>() - Eigen::Vector2d(w.x, w.y)).norm() <
          (initial.states[best].head<2>() - Eigen::Vector2d(w.x, w.y)).norm())
        best = j;
    times.push_back(initial.t[best]);
    from = best;
  }
  return times;
}

// K split over the segments in proportion to their times in `initial` (each at least one
// interval), uniform inside each: the fractions and each interval's segment.
void segmentMesh(const Map& map, const Trajectory& initial, int intervals, FirstGuess& first) {
  std::vector<double> ends = passageTimes(map, initial);
  ends.push_back(initial.t.back());
  const int segments = static_cast<int>(ends.size());
  const double duration = initial.duration();
  double begin = initial.t.front();
  int used = 0;
  for (int s = 0; s < segments; ++s) {
    const double share = std::max(ends[s] - begin, 0.0) / duration;
    begin = std::max(begin, ends[s]);
    const int left = segments - 1 - s;  // segments after this one, one interval each at least
    const int count = s + 1 == segments
                          ? std::max(1, intervals - used)
                          : std::clamp(static_cast<int>(std::lround(share * intervals)), 1,
                                       std::max(1, intervals - used - left));
    used += count;
    for (int k = 0; k < count; ++k) {
      first.fractions.push_back(std::max(share, 1e-6) / count);
      first.interval_segments.push_back(s);
    }
  }
  double total = 0;
  for (double f : first.fractions) total += f;
  for (double& f : first.fractions) f /= total;
}

// The initial trajectory cut at its waypoint passages, each piece shortcut (its ends kept) for
// the Shortcut guess.
std::vector<Trajectory> segmentRoutes(const Map& map, const Trajectory& initial,
                                      const RefinementOptions& options) {
  std::vector<std::size_t> ends;
  for (double t : passageTimes(map, initial))
    ends.push_back(segmentOf(initial.t, t + 1e-9 * std::max(1.0, std::abs(t))));
  ends.push_back(initial.t.size() - 1);
  for (std::size_t s = 0; s < ends.size(); ++s)  // on the passage knot itself, in order
    ends[s] = std::min(std::max(ends[s], s == 0 ? std::size_t{1} : ends[s - 1] + 1),
                       initial.t.size() - 1);
  std::vector<Trajectory> routes;
  std::size_t begin = 0;
  for (std::size_t s = 0; s < ends.size(); ++s) {
    Trajectory piece = initial;
    piece.t.assign(initial.t.begin() + begin, initial.t.begin() + ends[s] + 1);
    piece.states.assign(initial.states.begin() + begin, initial.states.begin() + ends[s] + 1);
    piece.controls.assign(piece.t.size(), Vec3::Zero());
    piece.reactions.assign(piece.t.size(), Vec3::Zero());
    if (piece.t.size() < 2) {  // a waypoint passed at the very knot of the previous one
      piece.t.push_back(piece.t.back());
      piece.states.push_back(piece.states.back());
    }
    routes.push_back(options.initial_guess == InitialGuessKind::Shortcut ? shortcutRoute(map, piece)
                                                                         : piece);
    begin = ends[s];
  }
  return routes;
}

// The Shortcut / Retimed guess per segment (segmentRoutes): each piece retimed rest-to-rest over
// its own slow duration with the course turned the short way to the segment end's (the
// waypoint's theta, the goal's, else the initial trajectory's there), K split in proportion to
// those durations.
void segmentedRetime(const Map& map, const Trajectory& initial, const RefinementOptions& options,
                     FirstGuess& first) {
  const std::vector<Trajectory> routes = segmentRoutes(map, initial, options);
  const std::size_t segments = routes.size();
  std::vector<double> durations;
  for (const Trajectory& route : routes) durations.push_back(slowDuration(routeLength(route)));
  double total = 0;
  for (double d : durations) total += d;
  int used = 0;
  double theta = map.start.theta;
  CollocationGuess& guess = first.guess;
  guess.duration = total;
  for (std::size_t s = 0; s < segments; ++s) {
    const int left = static_cast<int>(segments - 1 - s);
    const int count =
        s + 1 == segments
            ? std::max(1, options.intervals - used)
            : std::clamp(static_cast<int>(std::lround(durations[s] / total * options.intervals)), 1,
                         std::max(1, options.intervals - used - left));
    used += count;
    for (int k = 0; k < count; ++k) {
      first.fractions.push_back(durations[s] / total / count);
      first.interval_segments.push_back(static_cast<int>(s));
    }
    const MapWaypoint end = segmentEnd(map, s);
    const double wanted = end.theta ? *end.theta : routes[s].states.back()(2);
    const double course = theta + std::remainder(wanted - theta, 2 * kPi);
    const CollocationGuess piece = retime(map, routes[s], count, durations[s], course, theta);
    guess.points.insert(guess.points.end(), piece.points.begin() + (s == 0 ? 0 : 1),
                        piece.points.end());
    theta = course;
  }
  double sum = 0;
  for (double f : first.fractions) sum += f;
  for (double& f : first.fractions) f /= sum;
  first.goal_course = theta;
  guess.points.front().head<6>() << map.start.x, map.start.y, map.start.theta, map.start.v;
}

// The positions of a route's states.
std::vector<Eigen::Vector2d> routePoints(const Trajectory& route) {
  std::vector<Eigen::Vector2d> points;
  points.reserve(route.states.size());
  for (const PlanarState& state : route.states) points.push_back(state.head<2>());
  return points;
}

}  // namespace

RouteShape firstGuessRouteShape(const Map& map, const Trajectory& initial,
                                const RefinementOptions& options) {
  if (options.initial_guess == InitialGuessKind::Resampled)
    return polylineShape(routePoints(initial));
  if (map.waypoints.empty())
    return polylineShape(routePoints(options.initial_guess == InitialGuessKind::Shortcut
                                         ? shortcutRoute(map, initial)
                                         : initial));
  // Segment by segment: a waypoint joins two pieces that each start and end as their guess does.
  RouteShape shape;
  for (const Trajectory& piece : segmentRoutes(map, initial, options)) {
    const RouteShape part = polylineShape(routePoints(piece));
    shape.length += part.length;
    shape.turning += part.turning;
  }
  return shape;
}

FirstGuess firstGuess(const Map& map, const Trajectory& initial, const RefinementOptions& options) {
  auto nearestCourse = [&](double course) {  // the goal course's representative nearest `course`
    return map.goal.theta + 2 * kPi * std::round((course - map.goal.theta) / (2 * kPi));
  };
  FirstGuess first;
  if (!map.waypoints.empty() && options.initial_guess != InitialGuessKind::Resampled) {
    segmentedRetime(map, initial, options, first);
    return first;
  }
  if (!map.waypoints.empty()) {
    segmentMesh(map, initial, options.intervals, first);
    first.guess = resample(map, initial, first.fractions);
    first.goal_course = nearestCourse(first.guess.points.back()(2));
    return first;
  }
  if (options.initial_guess == InitialGuessKind::Resampled) {
    first.guess =
        resample(map, initial, std::vector<double>(options.intervals, 1.0 / options.intervals));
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
  const double duration = slowDuration(length);
  first.guess = retime(map, route, options.intervals, duration, first.goal_course, map.start.theta);
  first.guess.points.front().head<6>() << map.start.x, map.start.y, map.start.theta, map.start.v;
  return first;
}

}  // namespace omniplan
