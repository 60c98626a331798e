#pragma once
// The feedback step of the `plan` pipeline (docs/feedback.md §5): the gains of a refined result.
#include "omniplan/planner/plan.hpp"

namespace omniplan {

// For a kVerified refined result: its trajectory gets its LQR gains (options.feedback_weights).
void addFeedback(const PlanOptions& options, PlanResult& result);

}  // namespace omniplan
