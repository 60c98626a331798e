#include "map_grid.hpp"

#include <fmt/core.h>
#include <cmath>
#include <filesystem>

#include "omniplan/core/occupancy_grid_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"

namespace omniplan {

namespace jf = json_fields;
namespace fs = std::filesystem;
using Eigen::Vector2d;

namespace {

bool unknownIsObstacle(const nlohmann::json& j) {
  if (!jf::has(j, "unknown")) return true;
  const std::string unknown = jf::string(j["unknown"], "map.unknown");
  if (unknown != "obstacle" && unknown != "free")
    throw InputError("map.unknown", "must be \"obstacle\" or \"free\", is \"" + unknown + "\"");
  return unknown == "obstacle";
}

// The loader names its fields "grid.<key>"; put them under map.occupancy_grid and name the file.
OccupancyGrid loadMapGridFile(const std::string& file) {
  try {
    return loadOccupancyGrid(file);
  } catch (const InputError& e) {
    const std::string& field = e.field();
    const std::string sub = field.rfind("grid", 0) == 0 ? field.substr(4) : "";
    throw InputError("map.occupancy_grid" + sub, e.reason() + " (grid file '" + file + "')");
  }
}

}  // namespace

void parseMapGrid(const nlohmann::json& j, const std::string& base_dir, Map& map) {
  if (!jf::has(j, "occupancy_grid")) {
    if (jf::has(j, "unknown")) throw InputError("map.unknown", "needs map.occupancy_grid");
    return;
  }
  fs::path file = jf::string(j["occupancy_grid"], "map.occupancy_grid");
  if (file.empty()) throw InputError("map.occupancy_grid", "must not be empty");
  if (file.is_relative()) file = fs::path(base_dir) / file;
  MapGrid grid;
  grid.file = fs::absolute(file).lexically_normal().string();
  grid.unknown_is_obstacle = unknownIsObstacle(j);
  grid.cells = std::make_shared<const OccupancyGrid>(loadMapGridFile(grid.file));
  grid.blocked = std::make_shared<const std::vector<std::uint8_t>>(
      blockedCells(*grid.cells, grid.unknown_is_obstacle));
  const OccupancyGrid& g = *grid.cells;
  grid.field = std::make_shared<const DistanceField>(g.width, g.height, g.resolution, g.origin,
                                                     *grid.blocked);
  grid.component_points =
      std::make_shared<const std::vector<Vector2d>>(blockedComponentPoints(g, *grid.blocked));
  map.grid = std::move(grid);
}

void gridExtent(const MapGrid& grid, Vector2d& min, Vector2d& max) {
  const OccupancyGrid& g = *grid.cells;
  min = g.origin;
  max = g.origin + g.resolution * Vector2d(g.width, g.height);
}

void checkGridPose(const std::string& path, const Vector2d& p, const Map& map) {
  if (!map.grid) return;
  const OccupancyGrid& g = *map.grid->cells;
  const Vector2d cell = (p - g.origin) / g.resolution;
  const double column = std::floor(cell(0)), row = std::floor(cell(1));
  if (column >= 0 && row >= 0 && column < g.width && row < g.height) {
    const std::size_t index =
        static_cast<std::size_t>(row) * g.width + static_cast<std::size_t>(column);
    if ((*map.grid->blocked)[index])
      throw InputError(
          path, fmt::format("in a blocked cell of the occupancy grid (column {}, row {}: {})",
                            column, row, g.data[index] < 0 ? "unknown" : "occupied"));
  } else {
    throw InputError(path, "outside the occupancy grid");
  }
  const double radius = map.vehicle->params().footprint_radius;
  const double clearance = map.grid->field->value(p).value;
  if (clearance < radius)
    throw InputError(path, fmt::format("footprint (radius {:.6g} m) is not clear of the occupancy "
                                       "grid's blocked cells: their distance is at least {:.6g} m "
                                       "(the distance field's bound, {:.3g} m, subtracted)",
                                       radius, clearance, map.grid->field->errorBound()));
}

void gridToJson(const Map& map, nlohmann::json& j) {
  if (!map.grid) return;
  j["occupancy_grid"] = map.grid->file;
  j["unknown"] = map.grid->unknown_is_obstacle ? "obstacle" : "free";
}

}  // namespace omniplan
