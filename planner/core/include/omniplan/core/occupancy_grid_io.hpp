#pragma once
// ROS map_server occupancy grids: a YAML file and its PGM or PNG image, read as nav2's
// map_server reads them (docs/grids.md). Every error is one InputError line naming the
// key, e.g. "grid.free_thresh: must be below occupied_thresh (0.65), is 0.7" or
// "grid.image: cannot read file 'maps/grid/missing.pgm'".
#include <cstdint>
#include <string>

#include "omniplan/constraints/occupancy_grid.hpp"
#include "omniplan/dynamics/error.hpp"

namespace omniplan {

struct GridLoadLimits {
  // Largest image accepted, width × height, checked from the image header before any pixel
  // memory is allocated (50 million cells: a 7000 × 7000 map, 350 × 350 m at 5 cm).
  std::uint64_t max_cells = 50'000'000;
};

// Reads the map_server YAML file `yaml_path` and its image (a path relative to the YAML file's
// folder, or absolute), and converts the pixels as nav2's map_server does: trinary (the
// default), scale or raw mode, negate, occupied_thresh and free_thresh. The grid's row 0 is the
// image's bottom row.
OccupancyGrid loadOccupancyGrid(const std::string& yaml_path, const GridLoadLimits& limits = {});

}  // namespace omniplan
