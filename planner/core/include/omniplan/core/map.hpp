#pragma once
// A planning problem: bounds, obstacles, start, goal, limits and the vehicle (docs/formats.md §2).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "omniplan/constraints/clearance.hpp"
#include "omniplan/dynamics/parameter_uncertainty.hpp"
#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

struct MapStart {
  double x = 0, y = 0, theta = 0;
  Vec3 v = Vec3::Zero();  // pseudovelocities
};

struct MapGoal {
  double x = 0, y = 0, theta = 0;
  double position_tolerance = 0.1;  // m
  double theta_tolerance = 0.2;     // rad
  bool stop = true;                 // arrive at rest
};

struct MapLimits {
  double voltage = 24;             // U_max [V]
  double reaction_margin = 1.0;    // ε [N]
  std::optional<double> friction;  // μ; adds |F_i| ≤ μ N_i when set
};

struct Map {
  std::string name;
  std::string source;        // file it was loaded from, if any
  std::string description;   // what the map is for (optional)
  std::string vehicle_file;  // the vehicle's file when the map names one (else empty: inline)
  std::shared_ptr<const Vehicle> vehicle;
  Eigen::Vector2d bounds_min, bounds_max;  // bounds.x = [min x, max x], bounds.y = [min y, max y]
  std::vector<CircleObstacle> circles;
  std::vector<BoxObstacle> boxes;
  std::vector<PolygonObstacle> polygons;
  MapStart start;
  MapGoal goal;
  MapLimits limits;
  // The vehicle's parameters known to this tolerance (docs/robust.md §1); empty: exact.
  ParameterUncertainty uncertainty;
};

}  // namespace omniplan
