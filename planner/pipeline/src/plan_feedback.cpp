#include "plan_feedback.hpp"

#include <cstdio>

#include "omniplan/core/closed_loop.hpp"
#include "omniplan/core/closed_loop_cases.hpp"

namespace omniplan {
namespace {

// The gains of a refined trajectory; with an uncertainty block the reserve the robust rows kept
// and the block itself. No voltage is reserved for the feedback without one.
void withFeedback(const Map& map, const PlanOptions& options, Trajectory& tr) {
  const bool robust = !map.uncertainty.empty();
  tr.feedback = computeFeedback(tr, options.feedback_weights,
                                robust ? voltageReserve(map.uncertainty, map.limits.voltage) : 0.0);
  if (robust) tr.uncertainty = map.uncertainty;
}

}  // namespace

void checkClosedLoop(const Map& map, const PlanOptions& options, RouteCandidate& candidate) {
  if (map.uncertainty.empty() || !candidate.refined() ||
      !candidate.refinement->verification.passed ||
      (candidate.refinement->robust && !candidate.refinement->robust->passed()))
    return;
  Trajectory tr = candidate.refinement->trajectory;
  withFeedback(map, options, tr);
  ClosedLoopOptions closed;
  closed.verification = options.verification;
  candidate.closed_loop = verifyClosedLoop(
      map, tr, robustCases(tr.vehicle, map.uncertainty, options.closed_loop_samples, options.seed),
      closed);
}

void addFeedback(const Map& map, const PlanOptions& options, PlanResult& result) {
  Trajectory& tr = result.trajectory;
  if (result.status != PlanStatus::kVerified ||
      tr.control_interpolation != ControlInterpolation::Linear)
    return;
  withFeedback(map, options, tr);
  if (result.chosen < 0) return;
  const RouteCandidate& chosen = result.candidates[static_cast<std::size_t>(result.chosen)];
  if (!chosen.closed_loop) return;
  result.closed_loop = chosen.closed_loop;
  tr.verification["closed_loop"] = chosen.closed_loop->summaryJson();
}

std::string closedLoopFailure(const std::vector<RouteCandidate>& candidates) {
  for (const RouteCandidate& c : candidates)
    if (c.closed_loop && !c.closed_loop->passed) {
      const ClosedLoopReport& r = *c.closed_loop;
      const ClosedLoopRun& worst = r.runs[r.worst];
      char figures[160];
      std::snprintf(figures, sizeof figures, "min N_i - eps %.4g N, tracking %.3g mm",
                    worst.min_reaction_margin, 1e3 * worst.max_tracking_error);
      return "the refined trajectory failed the closed-loop robust verification "
             "(docs/feedback.md §5): " +
             std::to_string(r.failed) + " of " + std::to_string(r.runs.size()) + " runs failed, " +
             std::to_string(r.lost_contact) + " lost contact; worst " + worst.label + " (" +
             figures + "); nothing was written";
    }
  return "";
}

}  // namespace omniplan
