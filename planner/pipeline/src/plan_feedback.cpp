#include "plan_feedback.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <optional>

#include "omniplan/collocation/robust_check.hpp"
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

// The worst closed-loop figures over the runs: min N_i − ε and min μN_i − |F_i| [N], the
// smallest clearance [m].
struct Shortfall {
  double reaction = std::numeric_limits<double>::infinity();
  double friction = std::numeric_limits<double>::infinity();
  double friction_ratio = 0;  // max |F_i| / N_i
  double clearance = std::numeric_limits<double>::infinity();
};
Shortfall worstMargins(const ClosedLoopReport& report) {
  Shortfall s;
  for (const ClosedLoopRun& run : report.runs) {
    s.reaction = std::min(s.reaction, run.min_reaction_margin);
    s.friction = std::min(s.friction, run.min_friction_margin);
    s.friction_ratio = std::max(s.friction_ratio, run.max_friction_ratio);
    s.clearance = std::min(s.clearance, run.min_clearance);
  }
  return s;
}

// Growth of a margin from a shortfall: in closed loop about 0.8 of a raise of ε reaches the
// worst run (open_field, docs/feedback.md §6), so 1.5 × the shortfall plus a step covers it.
constexpr double kShortfallFactor = 1.5;
constexpr double kReactionStep = 0.1;  // N
constexpr double kFrictionStep = 0.02;
constexpr double kMaxFrictionShare = 0.5;    // δ_μ stays below half of μ
constexpr double kClearanceStep = 0.001;     // m
constexpr double kMaxClearanceRaise = 0.05;  // m: the closed loop's tracking tolerance

// "eps + δ_N N, mu - δ_μ, clearance + δ_c mm": one round's margins, as the texts print them.
std::string marginsText(const ClosedLoopRetightening& r) {
  char text[100];
  std::snprintf(text, sizeof text, "eps + %.3f N, mu - %.3f, clearance + %.1f mm",
                r.reaction_margin_raise, r.friction_lowering, 1e3 * r.clearance_raise);
  return text;
}

// The refinement `r` of the tightened map, corner-checked again with `map`'s own reserves (a
// pass with the raised ones implies one here; the figures are `map`'s). The nominal rows and
// the dense verification did not change.
void toOwnLimits(const Map& map, RefinementResult& r) {
  if (r.success()) r.robust = checkRobustVertices(map, r.trajectory);
}

}  // namespace

std::optional<ClosedLoopRetightening> nextRetightening(const ClosedLoopReport& report,
                                                       const ClosedLoopRetightening& previous,
                                                       std::optional<double> friction,
                                                       double tolerance,
                                                       double clearance_tolerance) {
  const Shortfall worst = worstMargins(report);
  const bool reactions_short = worst.reaction < -tolerance;
  const bool friction_short = friction && worst.friction < -tolerance;
  const bool clearance_short = worst.clearance < -clearance_tolerance;
  if (!reactions_short && !friction_short && !clearance_short) return std::nullopt;
  ClosedLoopRetightening next;
  next.reaction_margin_raise = previous.reaction_margin_raise;
  next.friction_lowering = previous.friction_lowering;
  next.clearance_raise = previous.clearance_raise;
  if (clearance_short)  // the tracking error's reach past the obstacles
    next.clearance_raise =
        std::min(kMaxClearanceRaise,
                 next.clearance_raise + kShortfallFactor * -worst.clearance + kClearanceStep);
  if (reactions_short)
    next.reaction_margin_raise += kShortfallFactor * std::max(0.0, -worst.reaction) + kReactionStep;
  if (friction_short)  // the μ the worst run needed over the map's
    next.friction_lowering = std::min(
        kMaxFrictionShare * *friction,
        next.friction_lowering +
            kShortfallFactor * std::max(0.0, worst.friction_ratio - *friction) + kFrictionStep);
  return next;
}

void refineUntilClosedLoopHolds(const Map& map, const PlanOptions& options,
                                RouteCandidate& candidate, const Refiner& refine) {
  checkClosedLoop(map, options, candidate);
  ClosedLoopRetightening margins;  // δ_N = δ_μ = 0
  for (int round = 0; round < options.closed_loop_rounds; ++round) {
    if (!candidate.closed_loop || candidate.closed_loop->passed) return;
    const std::optional<ClosedLoopRetightening> next = nextRetightening(
        *candidate.closed_loop, margins, map.limits.friction,
        options.verification.reaction_tolerance, options.verification.clearance_tolerance);
    if (!next) return;  // tracking or the goal failed, not a margin: raising one cannot help
    margins = *next;
    // The robust rows' closed-loop reserves (docs/robust.md §1) raised; the nominal rows stay.
    Map tightened = map;
    tightened.uncertainty.reaction_reserve += margins.reaction_margin_raise;
    tightened.uncertainty.clearance_reserve += margins.clearance_raise;
    if (tightened.limits.friction)
      tightened.uncertainty.friction_reserve =
          std::min(map.uncertainty.friction_reserve + margins.friction_lowering,
                   kMaxFrictionShare * *map.limits.friction);
    RefinementResult again = refine(tightened);
    toOwnLimits(map, again);
    ClosedLoopRetightening record = margins;
    record.refined = again.success() && (!again.robust || again.robust->passed());
    if (!record.refined) {
      candidate.retightening.push_back(record);
      return;  // the last refinement and its failed check stand
    }
    candidate.refinement = std::move(again);
    checkClosedLoop(map, options, candidate);
    record.failed_runs = candidate.closed_loop->failed;
    record.min_reaction_margin = worstMargins(*candidate.closed_loop).reaction;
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
