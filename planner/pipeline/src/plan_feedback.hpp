#pragma once
// The feedback step of the `plan` pipeline (docs/feedback.md §5): the gains of a refined result
// and, when the map has an uncertainty block, the closed-loop robust verification of each robust
// refinement.
#include <functional>
#include <string>
#include <vector>

#include "omniplan/planner/plan.hpp"

namespace omniplan {

// The candidate's route refined on `map` (a tightened copy of the plan's map) with what is left
// of the refinements' budget.
using Refiner = std::function<RefinementResult(const Map&)>;

// With an uncertainty block, for a refinement that passed its verification: checkRobustness
// (omniplan/core/robustness.hpp) of its trajectory with gains against `map` — the open-loop
// corner check into its `robust`, and when that held the closed loop for the nominal vehicle, the
// box's vertices and options.closed_loop_samples samples seeded with options.seed, into
// candidate.closed_loop. While the closed loop fails on reactions, friction or the clearance and
// options.closed_loop_rounds are left, a re-refinement on withRaisedReserves(map, the suggested
// margins) (docs/feedback.md §6). A re-refinement that converges is checked the same way against
// `map`'s own limits and replaces the candidate's refinement; one that does not ends the rounds.
// Deterministic: the shortfalls decide. Nothing without an uncertainty block.
void refineUntilClosedLoopHolds(const Map& map, const PlanOptions& options,
                                RouteCandidate& candidate, const Refiner& refine);

// For a kVerified refined result: its trajectory gets its LQR gains (options.feedback_weights);
// with an uncertainty block also the voltage reserve, the block itself and, in its verification
// block, the chosen candidate's closed-loop figures (result.closed_loop).
void addFeedback(const Map& map, const PlanOptions& options, PlanResult& result);

// Why no refinement was kept when one failed the closed loop ("" when none did): one line.
std::string closedLoopFailure(const std::vector<RouteCandidate>& candidates);

}  // namespace omniplan
