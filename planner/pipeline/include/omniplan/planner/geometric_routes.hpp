#pragma once
// Candidate routes that do not come from OMPL (docs/planning.md §1.3): the shortest collision-free
// polylines of a visibility graph over the inflated obstacles, one per homotopy class, for the
// refinement's start. Deterministic and seed-independent, so every seed sees the same classes.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "omniplan/constraints/clearance.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"

namespace omniplan {

struct GeometricRouteOptions {
  int routes = 4;                 // at most this many, the shortest first, in distinct classes
  double node_offset = 0.05;      // m of footprint clearance at the graph's nodes round obstacles
  double edge_clearance = 0.01;   // m of footprint clearance every edge keeps (the shortcut's)
  int circle_sides = 12;          // nodes round a circle (a circumscribed regular polygon)
  double max_length_ratio = 1.2;  // longer than this × the shortest route: not a candidate
  // On a map with an occupancy grid: the A* lattice's step, and its cost's pull to the middle of
  // passages narrower than 2 × preferred_clearance (grid_routes.hpp).
  double grid_step = 0.05;           // m
  double preferred_clearance = 0.4;  // m of footprint clearance
  double clearance_weight = 2.0;     // a step at no clearance costs (1 + weight) × its length
  double guide_spacing = 2.5;        // m between the points of the OMPL search's guide
};

struct GeometricRoute {
  std::vector<Eigen::Vector2d> points;      // start, obstacle-hugging nodes, goal
  double length = 0;                        // m
  std::string signature;                    // homotopySignature of the points
  std::string method = "visibility-graph";  // or "grid-search" (a map with an occupancy grid)
  // Points along the route's middle for the OMPL search to pass (KinodynamicOptions::guide);
  // grid routes only, empty for visibility-graph ones.
  std::vector<Eigen::Vector2d> guide;
};

// Whether the footprint keeps `clearance` along the whole segment a–b (sphere tracing on the
// 1-Lipschitz clearance value; grazing segments within 1 mm of the limit count as blocked).
bool segmentClear(const ClearanceCondition& condition, const Eigen::Vector2d& a,
                  const Eigen::Vector2d& b, double clearance);

// The routes from the map's start to its goal position: a label-setting search over the
// visibility graph that keeps, per node, the cheapest path of each net-crossing vector of the
// obstacles' upward rays (no obstacle passed round more than once), so the goal's labels are the
// shortest route of each class. On a map with an occupancy grid instead: one route, an A*
// search over footprint-clear lattice points pulled taut, with a guide (grid_routes.hpp). Empty
// when the map is not a single move (waypoints, keep-in, heading rules or motion limits: the
// search handles those) or no route exists.
std::vector<GeometricRoute> geometricRoutes(const Map& map,
                                            const GeometricRouteOptions& options = {});

// The footprint's shortest lattice path (the grid routes' A* at `step`, without their pull to the
// middle of passages) from the map's start to its goal position, every point and edge keeping
// `clearance` m of footprint clearance; empty when there is none. It is the check that a
// generated map is solvable (omniplan generate) before it is written.
std::vector<Eigen::Vector2d> footprintLatticePath(const Map& map, double clearance, double step);

// The route as a trajectory the refinement can start from (geometry only): the map's start
// state, the points with zero velocities, the goal pose at rest; t by arc length at 1 m/s,
// controls zero, stage "route", planner the route's method. Not dynamically feasible: never
// verified or output, only refined.
Trajectory geometricRouteTrajectory(const Map& map, const GeometricRoute& route);

}  // namespace omniplan
