#include "plan_feedback.hpp"

#include <cstdio>
#include <optional>

#include "omniplan/core/closed_loop.hpp"
#include "omniplan/core/robustness.hpp"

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

// "eps + δ_N N, mu - δ_μ, clearance + δ_c mm": one round's margins, as the texts print them.
std::string marginsText(const ClosedLoopRetightening& r) {
  char text[100];
  std::snprintf(text, sizeof text, "eps + %.3f N, mu - %.3f, clearance + %.1f mm",
                r.reaction_margin_raise, r.friction_lowering, 1e3 * r.clearance_raise);
  return text;
}

// The robustness checks (docs/feedback.md §5) of a refinement of the route refined with the
// `applied` margins, against `map`'s own limits, with its gains: its corner check replaces
// refinement.robust (a pass with the raised reserves implies one here; the figures are `map`'s;
// the nominal rows and the dense verification did not change); the closed loop ran when it held.
// None without an uncertainty block or for a refinement that failed.
std::optional<RobustnessReport> checkRefinement(const Map& map, const PlanOptions& options,
                                                RefinementResult& refinement,
                                                const RetighteningMargins& applied) {
  if (map.uncertainty.empty() || !refinement.success() || !refinement.verification.passed)
    return std::nullopt;
  Trajectory tr = refinement.trajectory;
  withFeedback(map, options, tr);
  RobustnessOptions checks;
  checks.closed_loop_needs_open_loop = true;
  checks.samples = options.closed_loop_samples;
  checks.seed = options.seed;
  checks.closed_loop.verification = options.verification;
  checks.applied_margins = applied;
  RobustnessReport report = checkRobustness(map, tr, checks);
  refinement.robust = report.open_loop;
  return report;
}

}  // namespace

void refineUntilClosedLoopHolds(const Map& map, const PlanOptions& options,
                                RouteCandidate& candidate, const Refiner& refine) {
  if (!candidate.refinement) return;
  std::optional<RobustnessReport> check =
      checkRefinement(map, options, *candidate.refinement, RetighteningMargins{});
  if (check && check->closed_loop) candidate.closed_loop = check->closed_loop;
  for (int round = 0; round < options.closed_loop_rounds; ++round) {
    if (!candidate.closed_loop || candidate.closed_loop->passed) return;
    // None: tracking or the goal failed, not a margin: raising one cannot help.
    if (!check || !check->next_margins) return;
    const RetighteningMargins margins = *check->next_margins;
    RefinementResult again = refine(withRaisedReserves(map, margins));
    std::optional<RobustnessReport> again_check = checkRefinement(map, options, again, margins);
    ClosedLoopRetightening record(margins);
    record.refined = again_check && again_check->closed_loop;
    if (!record.refined) {
      candidate.retightening.push_back(record);
      return;  // the last refinement and its failed check stand
    }
    candidate.refinement = std::move(again);
    check = std::move(again_check);
    candidate.closed_loop = check->closed_loop;
    record.failed_runs = candidate.closed_loop->failed;
    record.min_reaction_margin = worstReactionMargin(*candidate.closed_loop);
    candidate.retightening.push_back(record);
  }
}

nlohmann::json retighteningJson(const std::vector<ClosedLoopRetightening>& rounds) {
  nlohmann::json out = nlohmann::json::array();
  for (const ClosedLoopRetightening& r : rounds) {
    nlohmann::json j = {{"reaction_margin_raise", r.reaction_margin_raise},
                        {"friction_lowering", r.friction_lowering},
                        {"clearance_raise", r.clearance_raise},
                        {"refined", r.refined}};
    if (r.refined) {
      j["failed_runs"] = r.failed_runs;
      j["min_reaction_margin"] = r.min_reaction_margin;
    }
    out.push_back(j);
  }
  return out;
}

std::string retighteningText(const std::vector<ClosedLoopRetightening>& rounds) {
  std::string text;
  for (std::size_t k = 0; k < rounds.size(); ++k) {
    const ClosedLoopRetightening& r = rounds[k];
    text += (k ? "; " : "") + std::to_string(k + 1) + ": " + marginsText(r) + " -> " +
            (r.refined ? std::to_string(r.failed_runs) + " runs failed" : "no verified refinement");
  }
  return text.empty() ? text : "closed-loop re-tightening (docs/feedback.md §6): " + text + "\n";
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
  if (!chosen.retightening.empty())
    tr.verification["closed_loop"]["retightening"] = retighteningJson(chosen.retightening);
}

namespace {

// The worst run's first failed check with its amount, e.g. "friction by 0.3, " ("" when none).
std::string firstViolation(const ClosedLoopRun& worst) {
  if (worst.violations.empty()) return "";
  char text[80];
  std::snprintf(text, sizeof text, "%s by %.3g, ", violationName(worst.violations.front().what),
                worst.violations.front().amount);
  return text;
}

// " after n re-refinement(s) (last: ...)" ("" without re-tightening rounds).
std::string roundsSuffix(const std::vector<ClosedLoopRetightening>& rounds) {
  if (rounds.empty()) return "";
  const ClosedLoopRetightening& last = rounds.back();
  return " after " + std::to_string(rounds.size()) +
         " re-refinement(s) (last: " + marginsText(last) +
         (last.refined ? "" : ": no verified refinement") + ")";
}

// "n of m runs failed, k lost contact; worst LABEL (check by x, figures)" of a failed report.
std::string closedLoopFigures(const ClosedLoopReport& r) {
  const ClosedLoopRun& worst = r.runs[r.worst];
  char figures[120];
  std::snprintf(figures, sizeof figures, "min N_i - eps %.4g N, tracking %.3g mm",
                worst.min_reaction_margin, 1e3 * worst.max_tracking_error);
  return std::to_string(r.failed) + " of " + std::to_string(r.runs.size()) + " runs failed, " +
         std::to_string(r.lost_contact) + " lost contact; worst " + worst.label + " (" +
         firstViolation(worst) + figures + ")";
}

}  // namespace

std::string closedLoopFailure(const std::vector<RouteCandidate>& candidates) {
  for (const RouteCandidate& c : candidates)
    if (c.closed_loop && !c.closed_loop->passed)
      return "the refined trajectory failed the closed-loop robust verification "
             "(docs/feedback.md §5): " +
             closedLoopFigures(*c.closed_loop) + roundsSuffix(c.retightening) +
             "; nothing was written";
  return "";
}

std::string robustRejection(const RouteCandidate& c) {
  if (!c.refined()) return "";
  if (c.refinement->robust && !c.refinement->robust->passed()) {
    const RobustVertexReport& r = *c.refinement->robust;
    char text[240];
    std::snprintf(text, sizeof text,
                  "open-loop corner check failed (docs/robust.md §4, %d corner vehicles): min N_i "
                  "- eps %.4g N, max |U_i| %.3f V of %.3f V",
                  r.vehicles, r.min_reaction_margin, r.max_voltage, r.voltage_allowance);
    char friction[80] = "";
    if (r.min_friction_margin)
      std::snprintf(friction, sizeof friction, ", min mu N_i - |F_i| %.4g N",
                    *r.min_friction_margin);
    return text + std::string(friction) + roundsSuffix(c.retightening);
  }
  if (c.closed_loop && !c.closed_loop->passed)
    return "closed loop (docs/feedback.md §5): " + closedLoopFigures(*c.closed_loop) +
           roundsSuffix(c.retightening);
  return "";
}

}  // namespace omniplan
