#pragma once
// The refinement's first guess from the initial (kinodynamic) trajectory (docs/planning.md §4).
#include "collocation_problem.hpp"
#include "omniplan/collocation/collocation.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"

namespace omniplan {

struct FirstGuess {
  CollocationGuess guess;  // on a uniform mesh of options.intervals
  double goal_course = 0;  // rad: the representative of the goal course the solve aims at
};

// options.initial_guess decides how: Retimed (its route, rest-to-rest, deliberately slow) or
// Resampled (its states and voltages as they are).
FirstGuess firstGuess(const Map& map, const Trajectory& initial, const RefinementOptions& options);

}  // namespace omniplan
