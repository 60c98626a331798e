#include "plan_feedback.hpp"

#include "omniplan/core/closed_loop.hpp"

namespace omniplan {

void addFeedback(const PlanOptions& options, PlanResult& result) {
  Trajectory& tr = result.trajectory;
  if (result.status != PlanStatus::kVerified ||
      tr.control_interpolation != ControlInterpolation::Linear)
    return;
  // No voltage is reserved for the feedback without an uncertainty block.
  tr.feedback = computeFeedback(tr, options.feedback_weights, 0);
}

}  // namespace omniplan
