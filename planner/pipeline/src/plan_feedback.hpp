#pragma once
// The feedback step of the `plan` pipeline (docs/feedback.md §5): the gains of a refined result
// and, when the map has an uncertainty block, the closed-loop robust verification of each robust
// refinement.
#include <functional>
#include <string>
#include <vector>

#include "omniplan/planner/plan.hpp"

namespace omniplan {

// With an uncertainty block, for a refinement that passed its verification and the open-loop
// corner check: its trajectory with gains, run in closed loop for the nominal vehicle, the box's
// vertices and options.closed_loop_samples samples seeded with options.seed, into
// candidate.closed_loop. Nothing otherwise.
void checkClosedLoop(const Map& map, const PlanOptions& options, RouteCandidate& candidate);

// The candidate's route refined on `map` (a tightened copy of the plan's map) with what is left
// of the refinements' budget.
using Refiner = std::function<RefinementResult(const Map&)>;

// checkClosedLoop and, while it fails on reactions or friction and options.closed_loop_rounds
// are left, a re-refinement on the map with ε raised by δ_N and μ lowered by δ_μ, both grown from
// the worst closed-loop shortfall (docs/feedback.md §6). A re-refinement that converges is
// verified and corner-checked against `map`'s own limits and replaces the candidate's
// refinement; one that does not ends the rounds. Deterministic: the shortfalls decide.
void refineUntilClosedLoopHolds(const Map& map, const PlanOptions& options,
                                RouteCandidate& candidate, const Refiner& refine);

// For a kVerified refined result: its trajectory gets its LQR gains (options.feedback_weights);
// with an uncertainty block also the voltage reserve, the block itself and, in its verification
// block, the chosen candidate's closed-loop figures (result.closed_loop).
void addFeedback(const Map& map, const PlanOptions& options, PlanResult& result);

// Why no refinement was kept when one failed the closed loop ("" when none did): one line.
std::string closedLoopFailure(const std::vector<RouteCandidate>& candidates);

}  // namespace omniplan
