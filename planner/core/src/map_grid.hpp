#pragma once
// A map's occupancy grid (docs/grids.md): the "occupancy_grid" and "unknown" keys, the
// default bounds, and the start/goal check against the blocked cells. Private to core.
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "omniplan/core/map.hpp"

namespace omniplan {

// Reads "occupancy_grid" (a map_server YAML file, relative to base_dir) and "unknown" into
// map.grid, and builds the distance field once. No "occupancy_grid": map.grid stays empty.
void parseMapGrid(const nlohmann::json& j, const std::string& base_dir, Map& map);
// The grid's rectangle [origin, origin + resolution·(width, height)] (the default bounds).
void gridExtent(const MapGrid& grid, Eigen::Vector2d& min, Eigen::Vector2d& max);
// Refuses a pose in a blocked cell, or whose footprint is not clear of the blocked cells by the
// distance field's lower bound (what every stage plans with).
void checkGridPose(const std::string& path, const Eigen::Vector2d& p, const Map& map);
// The keys parseMapGrid reads, for mapToJson (none without a grid).
void gridToJson(const Map& map, nlohmann::json& j);

}  // namespace omniplan
