#pragma once
// The refinement's first guess from the initial (kinodynamic) trajectory (docs/planning.md §4).
#include <vector>

#include "collocation_problem.hpp"
#include "omniplan/collocation/collocation.hpp"
#include "omniplan/collocation/node_count.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"

namespace omniplan {

struct FirstGuess {
  CollocationGuess guess;  // on the mesh below, or a uniform mesh of options.intervals
  double goal_course = 0;  // rad: the representative of the goal course the solve aims at
  // With waypoints: the mesh, K split over the segments in proportion to the initial
  // trajectory's segment times (its waypoint_times), uniform inside each (CollocationSetup).
  std::vector<double> fractions;
  std::vector<int> interval_segments;
};

// options.initial_guess decides how: Retimed (its route, rest-to-rest, deliberately slow) or
// Resampled (its states and voltages as they are). A map with waypoints is always resampled, on
// the segment mesh: the initial trajectory passed every waypoint and rule, and its timing puts
// each waypoint at a knot.
FirstGuess firstGuess(const Map& map, const Trajectory& initial, const RefinementOptions& options);

// The route that firstGuess retimes (the shortcut one by default; with waypoints, its pieces
// between them), or for Resampled the initial trajectory's path: what the node count looks at.
RouteShape firstGuessRouteShape(const Map& map, const Trajectory& initial,
                                const RefinementOptions& options);

}  // namespace omniplan
