// Maps with an occupancy grid (docs/grids.md): the keys, the default bounds, the pose checks
// and a whole plan whose every stage avoids the blocked cells.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/planner/plan.hpp"

using namespace omniplan;
using Eigen::Vector2d;

namespace {

const std::string kGridDir = std::string(OMNIPLAN_TEST_DATA_DIR) + "/grid";

nlohmann::json roomJson() {
  return json_fields::readFile(kGridDir + "/room.json", "map");
}

// The exact distance from p to the union of the grid's blocked squares, by brute force (the
// room's 60 × 48 cells), 0 inside one.
double bruteForceDistance(const MapGrid& grid, const Vector2d& p) {
  const OccupancyGrid& g = *grid.cells;
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < g.height; ++r)
    for (int c = 0; c < g.width; ++c) {
      if (!(*grid.blocked)[static_cast<std::size_t>(r) * g.width + c]) continue;
      const Vector2d lo = g.origin + g.resolution * Vector2d(c, r);
      const Vector2d hi = lo + Vector2d::Constant(g.resolution);
      const Vector2d d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
      best = std::min(best, d.norm());
    }
  return best;
}

void requireFieldError(nlohmann::json j, const std::string& field, const std::string& words) {
  try {
    mapFromJson(j, kGridDir);
    FAIL("no InputError for " << field);
  } catch (const InputError& e) {
    CHECK(e.field() == field);
    CHECK_THAT(e.reason(), Catch::Contains(words));
  }
}

}  // namespace

TEST_CASE("a map with an occupancy grid: bounds from its extent, the field built once") {
  const Map map = mapFromJson(roomJson(), kGridDir);
  REQUIRE(map.grid);
  CHECK(map.grid->unknown_is_obstacle);
  CHECK(map.bounds_min.isApprox(Vector2d(0, 0)));
  CHECK(map.bounds_max.isApprox(Vector2d(3.0, 2.4)));
  // The clearance every stage uses sees the pillar: the middle of the room is blocked.
  const ClearanceCondition clearance = clearanceCondition(map);
  CHECK(clearance.obstacleValue(Vector2d(1.5, 1.2)).value < 0);
  CHECK(clearance.obstacleValue(Vector2d(0.5, 1.2)).value > 0);
  // And it never claims more room than there is.
  for (double x = 0.1; x < 2.95; x += 0.137)
    for (double y = 0.1; y < 2.35; y += 0.113) {
      const Vector2d p(x, y);
      CHECK(clearance.obstacleValue(p).value + map.vehicle->params().footprint_radius <=
            bruteForceDistance(*map.grid, p) + 1e-12);
    }
  // Written back with the grid's file, it loads the same grid.
  const nlohmann::json again = mapToJson(map);
  CHECK(again.at("occupancy_grid") == map.grid->file);
  CHECK(again.at("unknown") == "obstacle");
}

TEST_CASE("grid map input errors name the field") {
  nlohmann::json j = roomJson();
  j["start"]["x"] = 1.5;  // inside the pillar
  requireFieldError(j, "map.start", "blocked cell");
  j = roomJson();
  j["goal"]["x"] = 2.75;  // 0.2 m from the wall's cells: not clear by the field's bound
  requireFieldError(j, "map.goal", "not clear of the occupancy grid");
  j = roomJson();
  j["unknown"] = "maybe";
  requireFieldError(j, "map.unknown", "\"obstacle\" or \"free\"");
  j = roomJson();
  j["occupancy_grid"] = "missing.yaml";
  requireFieldError(j, "map.occupancy_grid", "missing.yaml");
  j = roomJson();
  j.erase("occupancy_grid");
  j["unknown"] = "free";
  requireFieldError(j, "map.unknown", "needs map.occupancy_grid");
}

TEST_CASE("a plan on an occupancy grid is verified and clear of every blocked cell") {
  const Map map = mapFromJson(roomJson(), kGridDir);
  PlanOptions o;
  o.seed = 1;
  o.routes = 1;
  o.intervals = 40;
  o.jobs = 1;
  o.time_limit = 1e6;  // ends on its own: the first solution
  o.refine_time_limit = 1e6;
  const PlanResult r = planTrajectory(map, o);
  INFO(r.message);
  REQUIRE(r.status == PlanStatus::kVerified);
  REQUIRE(r.trajectory.stage == "refined");
  CHECK(r.verification.passed);
  const double radius = map.vehicle->params().footprint_radius;
  for (const PlanarState& s : r.trajectory.states)
    CHECK(bruteForceDistance(*map.grid, s.head<2>()) >= radius - 1e-6);
  // It goes around the pillar, which the straight line crosses.
  const auto beside = std::any_of(r.trajectory.states.begin(), r.trajectory.states.end(),
                                  [](const PlanarState& s) { return std::abs(s(1) - 1.2) > 0.4; });
  CHECK(beside);
}
