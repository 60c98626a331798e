// Visibility-graph routes in distinct homotopy classes (docs/planning.md §1.3).
#include "omniplan/planner/geometric_routes.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>

#include "grid_routes.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/planner/homotopy.hpp"

namespace omniplan {
namespace {

using Point = Eigen::Vector2d;

// Nodes round every obstacle, `offset` (footprint radius + clearance) from its boundary.
std::vector<Point> obstacleNodes(const Map& map, double offset, int circle_sides) {
  std::vector<Point> nodes;
  const int sides = std::max(3, circle_sides);
  for (const CircleObstacle& c : map.circles) {
    const double r = (c.radius + offset) / std::cos(kPi / sides);  // circumscribed polygon
    for (int k = 0; k < sides; ++k) {
      const double phi = 2 * kPi * k / sides;
      nodes.push_back(c.center + r * Point(std::cos(phi), std::sin(phi)));
    }
  }
  for (const BoxObstacle& b : map.boxes) {
    nodes.emplace_back(b.min.x() - offset, b.min.y() - offset);
    nodes.emplace_back(b.max.x() + offset, b.min.y() - offset);
    nodes.emplace_back(b.max.x() + offset, b.max.y() + offset);
    nodes.emplace_back(b.min.x() - offset, b.max.y() + offset);
  }
  for (const PolygonObstacle& p : map.polygons) {
    const std::size_t n = p.vertices.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Point& v = p.vertices[k];
      const Point in = v - p.vertices[(k + n - 1) % n], out = p.vertices[(k + 1) % n] - v;
      // Outward normals of the two edges at v (counterclockwise polygon: the right-hand normal).
      const Point n1 = Point(in.y(), -in.x()).normalized(),
                  n2 = Point(out.y(), -out.x()).normalized();
      nodes.push_back(v + offset * n1);
      nodes.push_back(v + offset * n2);
      const Point bisector = (n1 + n2).normalized();
      nodes.push_back(v + offset / std::max(0.5, bisector.dot(n1)) * bisector);
    }
  }
  return nodes;
}

// Net signed crossings of segment a→b with each obstacle's upward ray {x = c.x, y > c.y}
// (+1 left to right), as (obstacle, sign) pairs.
std::vector<std::pair<int, int>> rayCrossings(const Point& a, const Point& b,
                                              const std::vector<Point>& centres) {
  std::vector<std::pair<int, int>> crossings;
  for (std::size_t j = 0; j < centres.size(); ++j) {
    const Point& c = centres[j];
    const bool a_left = a.x() < c.x(), b_left = b.x() < c.x();
    if (a_left == b_left) continue;
    const double y = a.y() + (b.y() - a.y()) * (c.x() - a.x()) / (b.x() - a.x());
    if (y > c.y()) crossings.emplace_back(static_cast<int>(j), a_left ? 1 : -1);
  }
  return crossings;
}

struct Label {
  int node = 0;
  double cost = 0;
  int parent = -1;                   // index into the settled labels
  std::vector<signed char> crossed;  // net crossings per obstacle ray, each in {−1, 0, +1}
};

}  // namespace

bool segmentClear(const ClearanceCondition& condition, const Point& a, const Point& b,
                  double clearance) {
  constexpr double kGrazing = 1e-3;  // m: a step shorter than this counts as touching
  const double length = (b - a).norm();
  double along = 0;
  for (;;) {
    const Point p = length > 0 ? Point(a + (along / length) * (b - a)) : a;
    const double free = condition.value(p).value - clearance;  // this far on is clear
    if (free < kGrazing) return false;
    if (along >= length) return true;
    along = std::min(length, along + free);
  }
}

std::vector<GeometricRoute> geometricRoutes(const Map& map, const GeometricRouteOptions& options) {
  std::vector<GeometricRoute> routes;
  if (!isSingleMove(map) || options.routes < 1) return routes;
  if (map.grid) return gridRoutes(map, options);
  const ClearanceCondition condition = clearanceCondition(map);
  const Point start(map.start.x, map.start.y), goal(map.goal.x, map.goal.y);
  std::vector<Point> nodes = {start, goal};
  for (const Point& p :
       obstacleNodes(map, condition.footprintRadius() + options.node_offset, options.circle_sides))
    if (condition.value(p).value >= options.edge_clearance + 1e-3) nodes.push_back(p);
  const std::vector<Point> centres = obstacleCentres(map);

  // Visibility edges, each with its ray crossings.
  struct Edge {
    int to;
    double length;
    std::vector<std::pair<int, int>> crossings;
  };
  std::vector<std::vector<Edge>> edges(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i)
    for (std::size_t j = i + 1; j < nodes.size(); ++j) {
      if (!segmentClear(condition, nodes[i], nodes[j], options.edge_clearance)) continue;
      const double length = (nodes[j] - nodes[i]).norm();
      edges[i].push_back({static_cast<int>(j), length, rayCrossings(nodes[i], nodes[j], centres)});
      edges[j].push_back({static_cast<int>(i), length, rayCrossings(nodes[j], nodes[i], centres)});
    }

  // Label setting: labels leave the queue by (cost, insertion order); a node settles at most
  // `per_node` labels, each with a crossing vector of its own.
  const std::size_t per_node = static_cast<std::size_t>(options.routes) + 2;
  std::vector<Label> settled;
  std::vector<std::vector<int>> settled_at(nodes.size());
  using Entry = std::pair<std::pair<double, long>, Label>;
  auto later = [](const Entry& x, const Entry& y) { return x.first > y.first; };
  std::priority_queue<Entry, std::vector<Entry>, decltype(later)> queue(later);
  long pushed = 0;
  Label first;
  first.crossed.assign(centres.size(), 0);
  queue.push({{0.0, pushed++}, first});
  std::vector<int> goal_labels;
  while (!queue.empty() && goal_labels.size() < per_node) {
    Label label = queue.top().second;
    queue.pop();
    std::vector<int>& here = settled_at[static_cast<std::size_t>(label.node)];
    if (here.size() >= per_node) continue;
    const bool seen = std::any_of(here.begin(), here.end(), [&](int k) {
      return settled[static_cast<std::size_t>(k)].crossed == label.crossed;
    });
    if (seen) continue;
    const int index = static_cast<int>(settled.size());
    here.push_back(index);
    settled.push_back(label);
    if (label.node == 1) {  // the goal: a route, not extended further
      goal_labels.push_back(index);
      continue;
    }
    for (const Edge& e : edges[static_cast<std::size_t>(label.node)]) {
      Label next;
      next.node = e.to;
      next.cost = label.cost + e.length;
      next.parent = index;
      next.crossed = label.crossed;
      bool simple = true;  // no ray crossed twice the same way: no obstacle passed round twice
      for (const auto& [j, sign] : e.crossings) {
        const int value = next.crossed[static_cast<std::size_t>(j)] + sign;
        if (value < -1 || value > 1) simple = false;
        next.crossed[static_cast<std::size_t>(j)] = static_cast<signed char>(value);
      }
      if (simple) queue.push({{next.cost, pushed++}, std::move(next)});
    }
  }

  for (int k : goal_labels) {
    const Label& end = settled[static_cast<std::size_t>(k)];
    if (!(end.cost > 0)) break;  // the start is at the goal: nothing to refine
    if (!routes.empty() && end.cost > options.max_length_ratio * routes.front().length) break;
    GeometricRoute route;
    route.length = end.cost;
    for (int at = k; at >= 0; at = settled[static_cast<std::size_t>(at)].parent)
      route.points.push_back(
          nodes[static_cast<std::size_t>(settled[static_cast<std::size_t>(at)].node)]);
    std::reverse(route.points.begin(), route.points.end());
    route.signature = homotopySignature(route.points, centres);
    const bool repeated = std::any_of(routes.begin(), routes.end(), [&](const GeometricRoute& r) {
      return r.signature == route.signature;
    });
    if (!repeated) routes.push_back(std::move(route));
    if (routes.size() >= static_cast<std::size_t>(options.routes)) break;
  }
  return routes;
}

Trajectory geometricRouteTrajectory(const Map& map, const GeometricRoute& route) {
  Trajectory out = trajectoryHeader(map, "route", ControlInterpolation::ZeroOrderHold);
  out.planner = route.method;
  const double turn = map.goal.theta - map.start.theta;
  double along = 0;
  for (std::size_t k = 0; k < route.points.size(); ++k) {
    if (k > 0) along += (route.points[k] - route.points[k - 1]).norm();
    const double fraction = route.length > 0 ? along / route.length : 0.0;
    PlanarState state = PlanarState::Zero();
    state << route.points[k], map.start.theta + fraction * turn, 0, 0, 0;
    out.t.push_back(along);  // 1 m/s: only the order matters to the refinement's start
    out.states.push_back(state);
    out.controls.push_back(Vec3::Zero());
  }
  out.states.front().tail<3>() = map.start.v;
  return out;
}

}  // namespace omniplan
