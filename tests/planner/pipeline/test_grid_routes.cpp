// Routes on an occupancy grid (docs/grids.md §6–§7): the lattice search, string
// pulling, the guide, the blocked cells' components as the homotopy signature's obstacles, and
// the OMPL search guided along the route.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include "grid_routes.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/kinodynamic/kinodynamic.hpp"
#include "omniplan/planner/geometric_routes.hpp"
#include "omniplan/planner/homotopy.hpp"

using namespace omniplan;
using Eigen::Vector2d;

namespace {

const std::string kGridDir = std::string(OMNIPLAN_TEST_DATA_DIR) + "/grid";

Map roomMap() {
  return mapFromJson(json_fields::readFile(kGridDir + "/room.json", "map"), kGridDir);
}

double pathLength(const std::vector<Vector2d>& path) {
  double length = 0;
  for (std::size_t k = 1; k < path.size(); ++k) length += (path[k] - path[k - 1]).norm();
  return length;
}

// Components by union-find over 8-neighbours (another way than the flood fill).
int countComponents(const OccupancyGrid& g, const std::vector<std::uint8_t>& blocked) {
  std::vector<int> parent(blocked.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (int r = 0; r < g.height; ++r)
    for (int c = 0; c < g.width; ++c) {
      const int a = r * g.width + c;
      if (!blocked[a]) continue;
      for (int dr = 0; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          if (dr == 0 && dc <= 0) continue;
          const int rr = r + dr, cc = c + dc;
          if (rr >= g.height || cc < 0 || cc >= g.width || !blocked[rr * g.width + cc]) continue;
          parent[find(a)] = find(rr * g.width + cc);
        }
    }
  int roots = 0;
  for (std::size_t k = 0; k < blocked.size(); ++k)
    roots += blocked[k] && find(static_cast<int>(k)) == static_cast<int>(k);
  return roots;
}

}  // namespace

TEST_CASE("blocked components: one point inside each, as many as union-find counts",
          "[routes][grid]") {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    OccupancyGrid g;
    g.width = 17 + trial;
    g.height = 11 + trial % 5;
    g.resolution = 0.1;
    g.origin = Vector2d(-0.3, 0.7);
    std::bernoulli_distribution occupied(0.15 + 0.02 * trial);
    for (int k = 0; k < g.width * g.height; ++k)
      g.data.push_back(occupied(rng) ? OccupancyGrid::kOccupied : OccupancyGrid::kFree);
    const std::vector<std::uint8_t> blocked = blockedCells(g, true);
    const std::vector<Vector2d> points = blockedComponentPoints(g, blocked);
    CHECK(static_cast<int>(points.size()) == countComponents(g, blocked));
    for (const Vector2d& p : points) {
      const Vector2d cell = (p - g.origin) / g.resolution;
      CHECK(g.at(static_cast<int>(cell.x()), static_cast<int>(cell.y())) ==
            OccupancyGrid::kOccupied);
    }
  }
}

TEST_CASE("the grid route: a clear lattice path pulled taut, with its guide", "[routes][grid]") {
  const Map map = roomMap();
  const ClearanceCondition condition = clearanceCondition(map);
  const GeometricRouteOptions options;
  const Vector2d start(map.start.x, map.start.y), goal(map.goal.x, map.goal.y);
  const std::vector<Vector2d> path = latticePath(condition, start, goal, options);
  REQUIRE(path.size() > 2);
  CHECK(path.front() == start);
  CHECK(path.back() == goal);
  for (std::size_t k = 1; k < path.size(); ++k)
    CHECK(segmentClear(condition, path[k - 1], path[k], options.edge_clearance));

  const std::vector<Vector2d> taut = pullTaut(condition, path, options.edge_clearance);
  REQUIRE(taut.size() >= 3);  // the pillar is in the way of the straight line
  CHECK(taut.size() < path.size() / 4);
  CHECK(pathLength(taut) < pathLength(path));
  CHECK(pathLength(taut) >= (goal - start).norm());
  for (std::size_t k = 1; k < taut.size(); ++k)
    CHECK(segmentClear(condition, taut[k - 1], taut[k], options.edge_clearance));

  const std::vector<Vector2d> guide = guidePoints(path, 0.5);
  REQUIRE(!guide.empty());
  double along = 0, last = 0;
  std::size_t g = 0;
  for (std::size_t k = 1; k < path.size() && g < guide.size(); ++k) {
    along += (path[k] - path[k - 1]).norm();
    if (path[k] != guide[g]) continue;
    CHECK(along - last >= 0.5);
    CHECK(pathLength(path) - along >= 0.25);
    last = along;
    ++g;
  }
  CHECK(g == guide.size());  // every guide point is a path point, in order

  const std::vector<GeometricRoute> routes = geometricRoutes(map);
  REQUIRE(routes.size() == 1);
  CHECK(routes[0].method == "grid-search");
  CHECK(routes[0].points == taut);
  CHECK(routes[0].length == Approx(pathLength(taut)));
  CHECK(routes[0].guide == guidePoints(path, options.guide_spacing));  // none: 2.5 m apart
  // The room's walls and its pillar are separate components; the route winds round the pillar.
  const std::vector<Vector2d> centres = obstacleCentres(map);
  REQUIRE(centres.size() == map.grid->component_points->size());
  CHECK(centres.size() >= 2);
  CHECK(routes[0].signature == homotopySignature(taut, centres));
  CHECK(routes[0].signature != "0");
}

TEST_CASE("the guided search passes the guide's points and is verified on the map",
          "[routes][grid]") {
  const Map map = roomMap();
  const Vector2d start(map.start.x, map.start.y), goal(map.goal.x, map.goal.y);
  KinodynamicOptions options;
  options.seed = 3;
  options.time_limit = 1e6;  // the iteration budgets end it: deterministic
  options.guide = guidePoints(latticePath(clearanceCondition(map), start, goal, {}), 0.5);
  REQUIRE(options.guide.size() >= 3);
  options.guide_tolerance = 0.3;
  const KinodynamicResult a = planKinodynamic(map, options);
  REQUIRE(a.status == KinodynamicStatus::kSolved);
  CHECK_FALSE(a.stopped_by_time_limit);
  CHECK(a.trajectory.waypoint_times.empty());  // the guide is no task of the map's
  for (const Vector2d& point : options.guide) {
    double nearest = 1e9;
    for (const PlanarState& s : a.trajectory.states)
      nearest = std::min(nearest, (s.head<2>() - point).norm());
    CHECK(nearest <= options.guide_tolerance + 0.05);  // knots every 50 ms
  }
  const VerificationReport report = verifyTrajectory(map, a.trajectory);
  INFO(report.summaryText());
  CHECK(report.passed);
  const KinodynamicResult b = planKinodynamic(map, options);
  REQUIRE(b.status == KinodynamicStatus::kSolved);
  CHECK(b.trajectory.states == a.trajectory.states);
}
