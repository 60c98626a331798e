#include "omniplan/constraints/occupancy_grid.hpp"

#include <stdexcept>
#include <string>
#include <vector>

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

std::vector<Eigen::Vector2d> blockedComponentPoints(const OccupancyGrid& grid,
                                                    const std::vector<std::uint8_t>& blocked) {
  std::vector<Eigen::Vector2d> points;
  const long width = grid.width, height = grid.height;
  if (blocked.size() != static_cast<std::size_t>(width * height)) return points;
  std::vector<std::uint8_t> seen(blocked.size(), 0);
  std::vector<long> stack;
  for (long first = 0; first < width * height; ++first) {
    if (!blocked[static_cast<std::size_t>(first)] || seen[static_cast<std::size_t>(first)])
      continue;
    points.push_back(grid.origin + grid.resolution * Eigen::Vector2d((first % width) + 0.5,
                                                                     (first / width) + 0.5));
    seen[static_cast<std::size_t>(first)] = 1;
    stack.push_back(first);
    while (!stack.empty()) {  // flood fill, depth first: memory bounded by the component
      const long cell = stack.back();
      stack.pop_back();
      const long column = cell % width, row = cell / width;
      for (long dr = -1; dr <= 1; ++dr)
        for (long dc = -1; dc <= 1; ++dc) {
          const long c = column + dc, r = row + dr;
          if (c < 0 || r < 0 || c >= width || r >= height) continue;
          const auto next = static_cast<std::size_t>(r * width + c);
          if (blocked[next] && !seen[next]) {
            seen[next] = 1;
            stack.push_back(static_cast<long>(next));
          }
        }
    }
  }
  return points;
}

}  // namespace omniplan
