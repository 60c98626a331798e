// A long twisty route refines with the node count from the route (docs/planning.md §4, "Node
// count"): the serpentine maze's visibility-graph route gets more than the fixed K = 100 and its
// refinement verifies.
#include <catch2/catch.hpp>

#include <string>

#include "omniplan/collocation/collocation.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/planner/geometric_routes.hpp"

using namespace omniplan;

TEST_CASE("node count: the maze's geometric route refines with K from the route",
          "[planner][pipeline][node_count]") {
  // 18 m of corridor 1.2 m wide, 14 corners round 0.2 m walls (maze.json is the 36 m one).
  const Map map = loadMap(std::string(OMNIPLAN_TEST_DATA_DIR) + "/maze_short.json");
  const std::vector<GeometricRoute> routes = geometricRoutes(map, GeometricRouteOptions{});
  REQUIRE(!routes.empty());
  INFO("route " << routes.front().length << " m");
  RefinementOptions options;
  options.nodes_from_route = true;
  const RefinementResult result =
      refineTrajectory(map, geometricRouteTrajectory(map, routes.front()), options);
  INFO(result.ipopt_status << " " << result.message);
  REQUIRE(result.success());
  REQUIRE(!result.rounds.empty());
  CHECK(result.rounds.front().intervals > 100);
  REQUIRE(result.coarse_start);
  CHECK(result.coarse_start->intervals > 30);
  CHECK(verifyTrajectory(map, result.trajectory, options.verification).passed);
}
