// Greedy farthest-visible shortcut of the OMPL route, then Laplacian smoothing that keeps the
// footprint's clearance (docs/planning.md §4).
#include "route_shortcut.hpp"

#include <algorithm>
#include <cmath>

#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/error.hpp"

namespace omniplan {

namespace {

constexpr double kPi = 3.14159265358979323846;
// m: the smallest sphere-tracing step. A sample must clear half of it beyond the clearance, so
// that the stretch to the next sample is covered from both ends.
constexpr double kMinStep = 1e-3;

using Point = Eigen::Vector2d;

double polylineLength(const std::vector<Point>& points) {
  double length = 0;
  for (std::size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

// Vertex indices kept by the greedy shortcut: from each kept vertex, the farthest later one
// reachable by a clear segment, else the next one (the route's own segment, clear or not).
std::vector<Point> greedyShortcut(const ClearanceCondition& condition,
                                  const std::vector<Point>& points, double clearance) {
  std::vector<Point> kept{points.front()};
  const std::size_t last = points.size() - 1;
  std::size_t i = 0;
  while (i < last) {
    std::size_t next = i + 1;
    for (std::size_t j = last; j > i + 1; --j)
      if (segmentKeepsClearance(condition, points[i], points[j], clearance)) {
        next = j;
        break;
      }
    kept.push_back(points[next]);
    i = next;
  }
  return kept;
}

// Every segment split into equal pieces no longer than `spacing` (the length is unchanged).
std::vector<Point> resampled(const std::vector<Point>& points, double spacing) {
  std::vector<Point> out{points.front()};
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Point a = points[i - 1], b = points[i];
    const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int k = 1; k < pieces; ++k) out.push_back(a + (double(k) / pieces) * (b - a));
    out.push_back(b);
  }
  return out;
}

// Gauss–Seidel Laplacian passes with fixed ends. A move towards the neighbours' midpoint never
// lengthens the polyline (|a−q| + |q−b| is convex in q and least on the segment a–b); a move whose
// two new segments would not keep the clearance is not made.
void smooth(const ClearanceCondition& condition, std::vector<Point>& points,
            const RouteShortcutOptions& options) {
  for (int pass = 0; pass < options.smoothing_passes; ++pass)
    for (std::size_t i = 1; i + 1 < points.size(); ++i) {
      const Point midpoint = 0.5 * (points[i - 1] + points[i + 1]);
      const Point moved = points[i] + options.smoothing_step * (midpoint - points[i]);
      if (segmentKeepsClearance(condition, points[i - 1], moved, options.clearance) &&
          segmentKeepsClearance(condition, moved, points[i + 1], options.clearance))
        points[i] = moved;
    }
}

}  // namespace

bool segmentKeepsClearance(const ClearanceCondition& condition, const Eigen::Vector2d& a,
                           const Eigen::Vector2d& b, double clearance) {
  const double length = (b - a).norm();
  double along = 0;
  for (;;) {
    const Point p = length > 0 ? Point(a + (along / length) * (b - a)) : a;
    const double excess = condition.value(p).value - clearance;
    if (excess < 0.5 * kMinStep) return false;
    if (along >= length) return true;
    along = std::min(length, along + std::max(excess, kMinStep));
  }
}

Trajectory shortcutRoute(const Map& map, const Trajectory& route,
                         const RouteShortcutOptions& options) {
  if (route.states.size() < 2) throw InputError("trajectory", "needs at least two states");
  if (!(options.spacing > 0)) throw InputError("shortcut.spacing", "must be > 0");
  const ClearanceCondition condition = clearanceCondition(map);
  std::vector<Point> points;
  for (const PlanarState& state : route.states)
    if (points.empty() || (state.head<2>() - points.back()).norm() > 0)
      points.push_back(state.head<2>());
  if (points.size() < 2) points.push_back(points.front());  // the route stands still

  points = resampled(greedyShortcut(condition, points, options.clearance), options.spacing);
  smooth(condition, points, options);

  Trajectory out = route;
  out.states.clear();
  out.t.clear();
  out.controls.assign(points.size(), Vec3::Zero());
  out.reactions.clear();
  const double length = polylineLength(points);
  const double theta_first = route.states.front()(2);
  const double turn = std::remainder(route.states.back()(2) - theta_first, 2 * kPi);
  const double t0 = route.t.empty() ? 0.0 : route.t.front();
  double along = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i > 0) along += (points[i] - points[i - 1]).norm();
    const double fraction = length > 0 ? along / length : double(i) / (points.size() - 1);
    PlanarState state = PlanarState::Zero();
    state << points[i], theta_first + fraction * turn, 0, 0, 0;
    out.states.push_back(state);
    out.t.push_back(t0 + fraction * route.duration());
  }
  out.states.front() = route.states.front();
  out.states.back() = route.states.back();
  return out;
}

}  // namespace omniplan
