// The refinement's node count from its route (node_count.hpp): a short route keeps the fixed K,
// a long twisty one gets length / spacing + per_radian × turning intervals, capped.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "omniplan/collocation/node_count.hpp"

using namespace omniplan;

namespace {
constexpr double kPi = 3.14159265358979323846;

// A serpentine of `lanes` straight lanes `lane` m long joined by `step` m steps: two right-angle
// corners per join.
std::vector<Eigen::Vector2d> serpentine(int lanes, double lane, double step) {
  std::vector<Eigen::Vector2d> points{{0, 0}};
  for (int k = 0; k < lanes; ++k) {
    const double x = k % 2 == 0 ? lane : 0.0;
    points.emplace_back(x, k * step);
    if (k + 1 < lanes) points.emplace_back(x, (k + 1) * step);
  }
  return points;
}
}  // namespace

TEST_CASE("node count: a polyline's length and turning", "[planner][collocation][node_count]") {
  const RouteShape bend = polylineShape({{0, 0}, {3, 0}, {3, 0}, {3, 4}});  // a repeated point
  CHECK(bend.length == Approx(7.0));
  CHECK(bend.turning == Approx(kPi / 2));
  const RouteShape back = polylineShape({{0, 0}, {1, 0}, {0, 0}});  // a full reversal
  CHECK(back.turning == Approx(kPi));
  const RouteShape snake = polylineShape(serpentine(8, 3.0, 1.4));
  CHECK(snake.length == Approx(8 * 3.0 + 7 * 1.4));
  CHECK(snake.turning == Approx(14 * kPi / 2));
  CHECK(polylineShape({{1, 1}}).length == 0);
}

TEST_CASE("node count: a short route keeps K = 100, a long twisty one grows in proportion",
          "[planner][collocation][node_count]") {
  const NodeCountRule rule;
  // A shipped-map-sized route: 12 m and two right-angle corners want 12 / 0.3 + 6π ≈ 59.
  const RouteShape short_route{12.0, kPi};
  REQUIRE(short_route.length / rule.spacing + rule.per_radian * short_route.turning < 100);
  CHECK(nodeScale(short_route) == 1.0);
  CHECK(scaledIntervals(100, nodeScale(short_route)) == 100);
  CHECK(scaledIntervals(30, nodeScale(short_route)) == 30);
  // The serpentine: 33.8 m and 7π rad want 33.8 / 0.3 + 6 × 7π intervals.
  const RouteShape snake = polylineShape(serpentine(8, 3.0, 1.4));
  const double wanted = snake.length / rule.spacing + rule.per_radian * snake.turning;
  REQUIRE(wanted > 100);
  const double scale = nodeScale(snake);
  CHECK(scale == Approx(wanted / 100));
  CHECK(scaledIntervals(100, scale) == static_cast<int>(std::lround(wanted)));
  CHECK(scaledIntervals(30, scale) == static_cast<int>(std::lround(0.3 * wanted)));
  // More turning, more nodes; and a cap of max_scale × 100.
  CHECK(nodeScale(RouteShape{snake.length, 2 * snake.turning}) > scale);
  CHECK(nodeScale(RouteShape{1e4, 0}) == rule.max_scale);
  CHECK(scaledIntervals(100, nodeScale(RouteShape{1e4, 0})) == 800);
}
