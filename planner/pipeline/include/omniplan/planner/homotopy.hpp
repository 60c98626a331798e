#pragma once
// Which way a route goes round each obstacle (docs/planning.md §3.2): the homotopy signature that
// tells the candidate routes of `plan` apart.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "omniplan/core/map.hpp"

namespace omniplan {

// One point inside each obstacle, in the map's order: circles, boxes, polygons (centre, box
// centre, vertex mean of the convex polygon).
std::vector<Eigen::Vector2d> obstacleCentres(const Map& map);

// How often the closed loop "route, then the straight line from its end back to its start" winds
// counterclockwise round `point`: routes with the same ends that pass `point` on the same side
// give the same number, the two sides differ by one. 0 for fewer than two points.
int windingNumber(const std::vector<Eigen::Vector2d>& route, const Eigen::Vector2d& point);

// The winding numbers round every obstacle centre, as text: "0,+1,-1" (one per obstacle, in
// obstacleCentres' order; "" on a map without obstacles).
std::string homotopySignature(const std::vector<Eigen::Vector2d>& route,
                              const std::vector<Eigen::Vector2d>& centres);

}  // namespace omniplan
