#include "omniplan/constraints/occupancy_grid.hpp"

#include <stdexcept>
#include <string>

namespace omniplan {

std::int8_t OccupancyGrid::at(int column, int row) const {
  if (column < 0 || column >= width || row < 0 || row >= height)
    throw std::out_of_range("OccupancyGrid::at(" + std::to_string(column) + ", " +
                            std::to_string(row) + ") outside a " + std::to_string(width) + " x " +
                            std::to_string(height) + " grid");
  return data.at(static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(column));
}

std::vector<std::uint8_t> blockedCells(const OccupancyGrid& grid, bool unknown_is_obstacle) {
  std::vector<std::uint8_t> blocked(grid.data.size());
  for (std::size_t k = 0; k < grid.data.size(); ++k) {
    const std::int8_t v = grid.data[k];
    blocked[k] = v >= OccupancyGrid::kOccupied || (unknown_is_obstacle && v < 0) ? 1 : 0;
  }
  return blocked;
}

}  // namespace omniplan
