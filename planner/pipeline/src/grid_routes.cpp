// Grid routes (grid_routes.hpp, docs/grids.md §6).
#include "grid_routes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "omniplan/core/map_io.hpp"
#include "omniplan/planner/homotopy.hpp"

namespace omniplan {
namespace {

using Point = Eigen::Vector2d;

// The lattice: points min + step·(i + ½, j + ½) over the condition's bounds.
struct Lattice {
  Point min;
  double step = 0;
  long nx = 0, ny = 0;

  Point at(long index) const {
    return min + step * Point(static_cast<double>(index % nx) + 0.5,
                              static_cast<double>(index / nx) + 0.5);
  }
  long nearest(const Point& p) const {
    const long i = std::clamp(static_cast<long>(std::floor((p.x() - min.x()) / step)), 0L, nx - 1);
    const long j = std::clamp(static_cast<long>(std::floor((p.y() - min.y()) / step)), 0L, ny - 1);
    return j * nx + i;
  }
};

// The lattice point nearest `p` (within `radius` m) that is free and joined to `p` by a segment
// keeping `clearance`; −1 when there is none.
long attach(const Lattice& lattice, const ClearanceCondition& condition, const Point& p,
            double node_clearance, double clearance, double radius) {
  const long centre = lattice.nearest(p), ci = centre % lattice.nx, cj = centre / lattice.nx;
  const long reach = static_cast<long>(std::ceil(radius / lattice.step));
  long best = -1;
  double best_distance = std::numeric_limits<double>::infinity();
  for (long j = std::max(0L, cj - reach); j <= std::min(lattice.ny - 1, cj + reach); ++j)
    for (long i = std::max(0L, ci - reach); i <= std::min(lattice.nx - 1, ci + reach); ++i) {
      const long index = j * lattice.nx + i;
      const Point q = lattice.at(index);
      const double distance = (q - p).norm();
      if (distance >= best_distance || distance > radius) continue;
      if (condition.value(q).value < node_clearance) continue;
      if (distance > 0 && !segmentClear(condition, p, q, clearance)) continue;
      best = index;
      best_distance = distance;
    }
  return best;
}

}  // namespace

std::vector<Point> latticePath(const ClearanceCondition& condition, const Point& start,
                               const Point& goal, const GeometricRouteOptions& options) {
  Lattice lattice;
  lattice.min = condition.boundsMin();
  lattice.step = options.grid_step;
  const Point extent = condition.boundsMax() - condition.boundsMin();
  lattice.nx = std::max(1L, static_cast<long>(std::floor(extent.x() / lattice.step)));
  lattice.ny = std::max(1L, static_cast<long>(std::floor(extent.y() / lattice.step)));
  const double clearance = options.edge_clearance;
  const double node_clearance = clearance + lattice.step * std::sqrt(0.5);  // edges keep it
  const double attach_radius = 4 * lattice.step;
  const long source = attach(lattice, condition, start, node_clearance, clearance, attach_radius);
  const long target = attach(lattice, condition, goal, node_clearance, clearance, attach_radius);
  if (source < 0 || target < 0) return {};

  const auto n = static_cast<std::size_t>(lattice.nx * lattice.ny);
  constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> clear(n, kUnknown), cost(n, std::numeric_limits<float>::infinity());
  std::vector<long> parent(n, -1);
  std::vector<char> closed(n, 0);
  auto clearanceAt = [&](long index) {
    float& c = clear[static_cast<std::size_t>(index)];
    if (std::isnan(c)) c = static_cast<float>(condition.value(lattice.at(index)).value);
    return static_cast<double>(c);
  };
  const Point target_point = lattice.at(target);
  auto heuristic = [&](long index) {  // octile distance: no step is cheaper than its length
    const Point d = (lattice.at(index) - target_point).cwiseAbs();
    return std::max(d.x(), d.y()) + (std::sqrt(2.0) - 1) * std::min(d.x(), d.y());
  };
  using Entry = std::pair<double, long>;  // (cost + heuristic, index); ties by index
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[static_cast<std::size_t>(source)] = 0;
  open.push({heuristic(source), source});
  while (!open.empty()) {
    const long at = open.top().second;
    open.pop();
    if (closed[static_cast<std::size_t>(at)]) continue;
    closed[static_cast<std::size_t>(at)] = 1;
    if (at == target) break;
    const long i = at % lattice.nx, j = at / lattice.nx;
    for (long dj = -1; dj <= 1; ++dj)
      for (long di = -1; di <= 1; ++di) {
        const long ni = i + di, nj = j + dj;
        if ((di == 0 && dj == 0) || ni < 0 || nj < 0 || ni >= lattice.nx || nj >= lattice.ny)
          continue;
        const long next = nj * lattice.nx + ni;
        if (closed[static_cast<std::size_t>(next)]) continue;
        const double c = clearanceAt(next);
        if (c < node_clearance) continue;
        const double length = lattice.step * (di != 0 && dj != 0 ? std::sqrt(2.0) : 1.0);
        const double factor =
            1 + options.clearance_weight * std::max(0.0, 1 - c / options.preferred_clearance);
        const double g = cost[static_cast<std::size_t>(at)] + length * factor;
        if (g < cost[static_cast<std::size_t>(next)]) {
          cost[static_cast<std::size_t>(next)] = static_cast<float>(g);
          parent[static_cast<std::size_t>(next)] = at;
          open.push({g + heuristic(next), next});
        }
      }
  }
  if (!closed[static_cast<std::size_t>(target)]) return {};
  std::vector<Point> path = {goal};
  for (long at = target; at >= 0; at = parent[static_cast<std::size_t>(at)])
    path.push_back(lattice.at(at));
  path.push_back(start);
  std::reverse(path.begin(), path.end());
  return path;
}

std::vector<Point> pullTaut(const ClearanceCondition& condition, const std::vector<Point>& path,
                            double clearance) {
  if (path.size() < 3) return path;
  std::vector<Point> taut = {path.front()};
  std::size_t at = 0;
  while (at + 1 < path.size()) {
    std::size_t next = at + 1;  // consecutive points are joined by a clear lattice edge
    // Doubling then bisection on the reach: visibility along a path is nearly monotone.
    std::size_t step = 1;
    while (next + step < path.size() &&
           segmentClear(condition, path[at], path[next + step], clearance)) {
      next += step;
      step *= 2;
    }
    for (; step > 0; step /= 2)
      if (next + step < path.size() &&
          segmentClear(condition, path[at], path[next + step], clearance))
        next += step;
    taut.push_back(path[next]);
    at = next;
  }
  return taut;
}

std::vector<Point> guidePoints(const std::vector<Point>& path, double spacing) {
  std::vector<Point> points;
  double total = 0;
  for (std::size_t k = 1; k < path.size(); ++k) total += (path[k] - path[k - 1]).norm();
  double along = 0, next = spacing;
  for (std::size_t k = 1; k < path.size(); ++k) {
    along += (path[k] - path[k - 1]).norm();
    if (along >= next && total - along >= spacing / 2) {
      points.push_back(path[k]);
      next = along + spacing;
    }
  }
  return points;
}

std::vector<GeometricRoute> gridRoutes(const Map& map, const GeometricRouteOptions& options) {
  const ClearanceCondition condition = clearanceCondition(map);
  const Point start(map.start.x, map.start.y), goal(map.goal.x, map.goal.y);
  const std::vector<Point> path = latticePath(condition, start, goal, options);
  if (path.size() < 2) return {};
  GeometricRoute route;
  route.method = "grid-search";
  route.points = pullTaut(condition, path, options.edge_clearance);
  for (std::size_t k = 1; k < route.points.size(); ++k)
    route.length += (route.points[k] - route.points[k - 1]).norm();
  if (!(route.length > 0)) return {};
  route.signature = homotopySignature(route.points, obstacleCentres(map));
  route.guide = guidePoints(path, options.guide_spacing);
  return {route};
}

std::vector<Point> footprintLatticePath(const Map& map, double clearance, double step) {
  GeometricRouteOptions options;
  options.grid_step = step;
  options.edge_clearance = clearance;
  options.clearance_weight = 0;  // the shortest path: only whether one exists matters
  return latticePath(clearanceCondition(map), Point(map.start.x, map.start.y),
                     Point(map.goal.x, map.goal.y), options);
}

}  // namespace omniplan
