// The dense verification on an occupancy grid (docs/grids.md §4): it measures clearance with the
// distance field's lower bound S, so a point the interpolated distance alone would call clear,
// but whose footprint overlaps a blocked cell, is refused.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>

#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

using namespace omniplan;
using Eigen::Vector2d;

namespace {

constexpr int kCells = 21;           // a 2.1 × 2.1 m grid of 0.1 m cells
constexpr double kResolution = 0.1;  // m
constexpr int kLone = 10;            // the one blocked cell: column = row = 10
const Vector2d kCorner(1.1, 1.1);    // its upper-right corner [m]

// The grid with the lone blocked cell, and a map resting at `pose` on it (start = goal).
Map loneCellMap(const Vector2d& pose) {
  Map map;
  map.name = "lone_cell";
  map.vehicle = std::make_shared<const Vehicle>(
      loadVehicle(std::string(OMNIPLAN_SOURCE_DIR) + "/maps/vehicles/paper_symmetric.json"));
  auto cells = std::make_shared<OccupancyGrid>();
  cells->width = cells->height = kCells;
  cells->resolution = kResolution;
  cells->data.assign(kCells * kCells, OccupancyGrid::kFree);
  cells->data[kLone * kCells + kLone] = OccupancyGrid::kOccupied;
  MapGrid grid;
  grid.cells = cells;
  grid.blocked = std::make_shared<const std::vector<std::uint8_t>>(blockedCells(*cells, true));
  grid.field = std::make_shared<const DistanceField>(kCells, kCells, kResolution, Vector2d(0, 0),
                                                     *grid.blocked);
  map.grid = grid;
  map.bounds_min = Vector2d(-10, -10);  // far away: only the grid's blocked cells matter
  map.bounds_max = Vector2d(10, 10);
  map.start.x = map.goal.x = pose.x();
  map.start.y = map.goal.y = pose.y();
  map.limits.voltage = 40;
  return map;
}

// At rest at the map's start for 0.5 s (zero voltages keep it there).
Trajectory resting(const Map& map) {
  Trajectory t = trajectoryHeader(map, "refined", ControlInterpolation::ZeroOrderHold);
  for (double time : {0.0, 0.25, 0.5}) {
    PlanarState s = PlanarState::Zero();
    s << map.start.x, map.start.y, 0, 0, 0, 0;
    t.t.push_back(time);
    t.states.push_back(s);
    t.controls.push_back(Vec3::Zero());
  }
  return t;
}

}  // namespace

TEST_CASE("verification refuses a footprint on a blocked cell that the raw spline calls clear",
          "[verify][grid]") {
  const Map probe = loneCellMap(Vector2d(0.5, 0.5));
  const double radius = probe.vehicle->params().footprint_radius;
  const DistanceField& field = *probe.grid->field;
  // Diagonally off the cell's corner, where the distance is curved and the spline B (an average
  // of node distances) lies above it: true distance D = radius − 4 mm, the footprint overlaps.
  const double D = radius - 0.004;
  const Vector2d p = kCorner + D / std::sqrt(2.0) * Vector2d(1, 1);
  const double S = field.value(p).value, B = S + field.errorBound();
  INFO("D = " << D << " m, B = " << B << " m, S = " << S << " m, radius " << radius << " m");
  REQUIRE(B > radius);  // the interpolation alone would call the footprint clear
  REQUIRE(S < D);

  const Map map = loneCellMap(p);
  const VerificationReport colliding = verifyTrajectory(map, resting(map));
  CHECK_FALSE(colliding.passed);
  CHECK(colliding.min_clearance == Approx(S - radius).margin(1e-9));
  CHECK(colliding.min_clearance < -colliding.options.clearance_tolerance);

  // The same rest far enough out (S ≥ radius) passes: the refusal is the clearance's alone.
  const Vector2d clear_p =
      kCorner + (radius + field.errorBound() + 0.01) / std::sqrt(2.0) * Vector2d(1, 1);
  const Map clear_map = loneCellMap(clear_p);
  const VerificationReport clear = verifyTrajectory(clear_map, resting(clear_map));
  INFO(clear.summaryText());
  CHECK(clear.passed);
  CHECK(clear.min_clearance >= 0);
}
