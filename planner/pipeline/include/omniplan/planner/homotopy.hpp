#pragma once
// Which way a route goes round each obstacle (docs/planning.md §3.2): the homotopy signature that
// tells the candidate routes of `plan` apart.
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "omniplan/core/map.hpp"

namespace omniplan {

// One point inside each obstacle, in the map's order: circles, boxes, polygons (centre, box
// centre, vertex mean of the convex polygon), then one per connected component of the
// occupancy grid's blocked cells (MapGrid::component_points).
std::vector<Eigen::Vector2d> obstacleCentres(const Map& map);

// How often the closed loop "route, then the straight line from its end back to its start" winds
// counterclockwise round `point`: routes with the same ends that pass `point` on the same side
// give the same number, the two sides differ by one. 0 for fewer than two points.
int windingNumber(const std::vector<Eigen::Vector2d>& route, const Eigen::Vector2d& point);

// The obstacles the route winds round, as text (docs/planning.md §3.2): "+1@3 -1@17", one
// entry "winding number@obstacle index" per non-zero winding number, indices in obstacleCentres'
// order, ascending; "0" when it winds round none; "" on a map without obstacles. Two routes with
// the same ends are in the same homotopy class exactly when their signatures are equal.
std::string homotopySignature(const std::vector<Eigen::Vector2d>& route,
                              const std::vector<Eigen::Vector2d>& centres);

// The signature as printed and drawn: itself up to `max_entries` entries, else the count and a
// hash of it, "23 obstacles #3fa9c2" (the same signature, the same hash, on every machine).
std::string shortSignature(const std::string& signature, std::size_t max_entries = 6);

}  // namespace omniplan
