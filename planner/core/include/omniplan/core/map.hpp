#pragma once
// A planning problem: bounds, obstacles, start, waypoints, goal, limits, heading rules, keep-in
// regions and the vehicle (docs/formats.md §2).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "omniplan/constraints/clearance.hpp"
#include "omniplan/constraints/distance_field.hpp"
#include "omniplan/constraints/heading_rule.hpp"
#include "omniplan/constraints/motion_limits.hpp"
#include "omniplan/constraints/occupancy_grid.hpp"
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
  // The last segment's heading rule (else the map's) and keep-in polygons (besides the map's).
  std::optional<HeadingRule> heading;
  std::vector<PolygonObstacle> keep_in;
};

// A point visited in order between start and goal; it ends the segment before it.
struct MapWaypoint {
  double x = 0, y = 0;
  std::optional<double> theta;           // none: any heading
  double position_tolerance = 0.1;       // m
  double theta_tolerance = 0.2;          // rad, when theta is set
  bool stop = false;                     // at rest there (the goal's speed and yaw-rate tolerances)
  std::optional<HeadingRule> heading;    // rule of the segment ending here (else the map's)
  std::vector<PolygonObstacle> keep_in;  // for the segment ending here, besides the map's
};

struct MapLimits {
  double voltage = 24;             // U_max [V]
  double reaction_margin = 1.0;    // ε [N]
  std::optional<double> friction;  // μ; adds |F_i| ≤ μ N_i when set
  MotionLimits motion;             // max_speed, max_yaw_rate, ... (none: unlimited)
};

// An occupancy grid the map plans on besides its obstacles (docs/grids.md).
struct MapGrid {
  std::string file;                 // the map_server YAML file, absolute
  bool unknown_is_obstacle = true;  // "unknown": "obstacle" (default) or "free"
  std::shared_ptr<const OccupancyGrid> cells;
  std::shared_ptr<const std::vector<std::uint8_t>> blocked;  // blockedCells(cells, unknown…)
  std::shared_ptr<const DistanceField> field;                // built once at load from `blocked`
  // A point in each connected component of `blocked` (blockedComponentPoints): the obstacles of
  // the homotopy signatures.
  std::shared_ptr<const std::vector<Eigen::Vector2d>> component_points;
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
  std::optional<MapGrid> grid;  // "occupancy_grid": blocked cells besides the obstacles
  MapStart start;
  std::vector<MapWaypoint> waypoints;  // in order; segment k ends at waypoint k (or the goal)
  MapGoal goal;
  MapLimits limits;
  HeadingRule heading;                   // every segment's rule unless its end sets one (free)
  std::vector<PolygonObstacle> keep_in;  // for every segment (convex, counterclockwise)
  // The vehicle's parameters known to this tolerance (docs/robust.md §1); empty: exact.
  ParameterUncertainty uncertainty;
};

// Segments: waypoints.size() + 1, segment k from the start or waypoint k − 1 to waypoint k or the
// goal. Its end as a waypoint (the goal: its theta, tolerances and stop), its heading rule and its
// keep-in polygons (the map's, then the segment's own).
std::size_t segmentCount(const Map& map);
MapWaypoint segmentEnd(const Map& map, std::size_t segment);
const HeadingRule& segmentHeading(const Map& map, std::size_t segment);
std::vector<PolygonObstacle> segmentKeepIn(const Map& map, std::size_t segment);
// True when the map uses none of waypoints, motion limits, heading rules and keep-in: then every
// stage plans exactly as before these existed.
bool isSingleMove(const Map& map);

}  // namespace omniplan
