#pragma once
// An occupancy grid as ROS's nav_msgs/OccupancyGrid holds one (docs/grids.md): pure data,
// no I/O (planner/core/…/occupancy_grid_io.hpp reads the map_server files). Cell (c, r) covers
// [origin_x + c res, origin_x + (c + 1) res] × [origin_y + r res, origin_y + (r + 1) res].
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace omniplan {

struct OccupancyGrid {
  static constexpr std::int8_t kFree = 0;
  static constexpr std::int8_t kOccupied = 100;
  static constexpr std::int8_t kUnknown = -1;

  int width = 0, height = 0;                         // cells
  double resolution = 0;                             // m per cell
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // lower-left corner of cell (0, 0) [m]
  // Row-major, row 0 the BOTTOM row (nav2's OccupancyGrid.data): index row * width + column;
  // 0 (free) ... 100 (occupied), -1 unknown.
  std::vector<std::int8_t> data;

  // The value of cell (column, row); std::out_of_range outside the grid.
  std::int8_t at(int column, int row) const;
};

// The cells a plan must avoid, indexed as `grid.data` (1 blocked, 0 free). The rule is nav2
// costmap_2d's static layer with its default lethal_threshold 100: a cell is blocked when its
// value is >= 100 (OccupancyGrid::kOccupied), and, when `unknown_is_obstacle`, when it is
// negative (-1, unknown). So in every mode only "occupied" blocks: trinary cells are 0, 100 or -1;
// in scale mode 100 means occ > occupied_thresh (or exactly on it), and the graded values 1…99
// between the thresholds count as free; in raw mode the pixel value itself must be 100.
std::vector<std::uint8_t> blockedCells(const OccupancyGrid& grid, bool unknown_is_obstacle);

// One point per connected component of the blocked cells (8-neighbour connectivity, so that a
// diagonal wall is one obstacle): the centre of the component's first cell in index order, a
// point inside it for the homotopy signatures (docs/grids.md §6). `blocked` as blockedCells'.
std::vector<Eigen::Vector2d> blockedComponentPoints(const OccupancyGrid& grid,
                                                    const std::vector<std::uint8_t>& blocked);

}  // namespace omniplan
