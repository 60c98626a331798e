#pragma once
// The feedback step of the `plan` pipeline (docs/feedback.md §5): the gains of a refined result
// and, when the map has an uncertainty block, the closed-loop robust verification of each robust
// refinement.
#include <string>
#include <vector>

#include "omniplan/planner/plan.hpp"

namespace omniplan {

// With an uncertainty block, for a refinement that passed its verification and the open-loop
// corner check: its trajectory with gains, run in closed loop for the nominal vehicle, the box's
// vertices and options.closed_loop_samples samples seeded with options.seed, into
// candidate.closed_loop. Nothing otherwise.
void checkClosedLoop(const Map& map, const PlanOptions& options, RouteCandidate& candidate);

// For a kVerified refined result: its trajectory gets its LQR gains (options.feedback_weights);
// with an uncertainty block also the voltage reserve, the block itself and, in its verification
// block, the chosen candidate's closed-loop figures (result.closed_loop).
void addFeedback(const Map& map, const PlanOptions& options, PlanResult& result);

// Why no refinement was kept when one failed the closed loop ("" when none did): one line.
std::string closedLoopFailure(const std::vector<RouteCandidate>& candidates);

}  // namespace omniplan
