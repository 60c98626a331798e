#pragma once
// What a caller may set over a map file (`omniplan plan MAP --start … --goal … --vehicle …`,
// docs/grids.md §5): the start and goal poses and the vehicle of any map, and the limits of a
// bare occupancy grid, which is a map file too.
#include <optional>
#include <string>

#include <Eigen/Core>

#include "omniplan/core/map.hpp"

namespace omniplan {

struct MapOverrides {
  std::optional<Eigen::Vector3d> start, goal;  // x [m], y [m], θ [rad]; the start at rest
  std::string vehicle_file;                    // "": the map's (a bare grid: the paper vehicle)
  std::optional<double> voltage;               // U_max [V] (a bare grid: 40)
  std::optional<double> reaction_margin;       // ε [N] (a bare grid: 1)
  bool empty() const {
    return !start && !goal && vehicle_file.empty() && !voltage && !reaction_margin;
  }
};

// A JSON map file, or a map_server YAML file (a bare grid: `start` and `goal` required, bounds
// from the grid, the shipped maps' limits), with the overrides applied and every check of
// mapFromJson made after them. An error in an overridden value names the option (start, goal,
// vehicle, voltage, reaction_margin: InputField::option), any other the map's field.
Map loadMapWith(const std::string& file, const MapOverrides& overrides);

// Whether `file` names a map_server YAML file (by its extension, .yaml or .yml).
bool isGridFile(const std::string& file);

}  // namespace omniplan
