#pragma once
// The geometric route on a map with an occupancy grid (docs/grids.md §6): an A* search over
// a lattice of footprint-clear points, string-pulled into a taut polyline, with a guide for the
// OMPL search along it. Private to the pipeline; geometricRoutes calls it.
#include <vector>

#include "omniplan/constraints/clearance.hpp"
#include "omniplan/planner/geometric_routes.hpp"

namespace omniplan {

// The lattice path from `start` to `goal` (both included), each point's footprint clearance at
// least `clearance` + step·√2/2 so that every lattice edge keeps `clearance`; empty when the
// goal cannot be reached. Steps cost their length × (1 + weight · max(0, 1 − c / preferred)) at
// clearance c: the path keeps to the middle of passages narrower than 2 × preferred.
std::vector<Eigen::Vector2d> latticePath(const ClearanceCondition& condition,
                                         const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                         const GeometricRouteOptions& options);

// The fewest-corner polyline through `path`'s points that string pulling finds: from each kept
// point, the farthest later point of the path reachable by a segment keeping `clearance`.
std::vector<Eigen::Vector2d> pullTaut(const ClearanceCondition& condition,
                                      const std::vector<Eigen::Vector2d>& path, double clearance);

// Points every `spacing` m of arc length along `path`, neither its first nor its last point
// (nor one within spacing / 2 of the end).
std::vector<Eigen::Vector2d> guidePoints(const std::vector<Eigen::Vector2d>& path, double spacing);

// The route of a grid map (at most one: alternatives in other classes are not searched).
std::vector<GeometricRoute> gridRoutes(const Map& map, const GeometricRouteOptions& options);

}  // namespace omniplan
