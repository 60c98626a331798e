#pragma once
// The OMPL route made shorter and smoother for the collocation's first guess (docs/planning.md
// §4): pure geometry on the map and the route's poses, no timing. The retiming in collocation.cpp
// then turns the new geometry into the guess.
#include <vector>

#include "omniplan/constraints/clearance.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"

namespace omniplan {

struct RouteShortcutOptions {
  double clearance = 0.01;      // m every new segment keeps from every obstacle and the bounds
  double spacing = 0.05;        // m between the points the smoothing moves
  int smoothing_passes = 30;    // Laplacian passes
  double smoothing_step = 0.5;  // fraction of the way to the neighbours' midpoint per pass
};

// Whether the whole segment a–b keeps `clearance` (ClearanceCondition::value ≥ clearance at every
// point, not only at samples): the value is 1-Lipschitz in the position, so a point with value v
// clears the next v − clearance metres of the segment (sphere tracing).
bool segmentKeepsClearance(const ClearanceCondition& condition, const Eigen::Vector2d& a,
                           const Eigen::Vector2d& b, double clearance);

// The route shortcut greedily (from each kept vertex to the farthest later vertex the straight
// segment to which keeps the clearance; the next vertex when none does), resampled at `spacing`,
// then smoothed by Laplacian passes that revert any move whose two segments would not keep the
// clearance. Never longer than the route (each step shortens or keeps the length). The first and
// last states are the route's, exactly; in between the course runs linearly in arc length the
// short way from the first to the last, pseudovelocities zero (geometry only). `t` spreads the
// route's duration by arc length; the other fields are the route's.
Trajectory shortcutRoute(const Map& map, const Trajectory& route,
                         const RouteShortcutOptions& options = {});

}  // namespace omniplan
