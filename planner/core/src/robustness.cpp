#include "omniplan/core/robustness.hpp"

#include <algorithm>
#include <limits>
#include <random>
#include <string>

namespace omniplan {

nlohmann::json toJson(const ParameterDeviation& d) {
  return {{"mass", d.mass},
          {"com_height", d.com_height},
          {"com_offset_xi", d.com_offset_xi},
          {"com_offset_eta", d.com_offset_eta},
          {"yaw_inertia", d.yaw_inertia},
          {"motor_c1", d.motor_c1},
          {"motor_c2", d.motor_c2}};
}

std::vector<VehicleCase> robustCases(const VehicleParams& nominal, const ParameterUncertainty& u,
                                     std::size_t samples, unsigned long seed) {
  std::vector<VehicleCase> cases{{"nominal", nominal, toJson(ParameterDeviation{})}};
  if (u.empty()) return cases;
  auto add = [&](const std::string& label, const ParameterDeviation& d) {
    cases.push_back({label, perturbedParams(nominal, d), toJson(d)});
  };
  const std::vector<ParameterDeviation> vertices = boxRimVertices(u);
  for (std::size_t k = 0; k < vertices.size(); ++k)
    add("vertex " + std::to_string(k + 1), vertices[k]);
  std::mt19937_64 rng(seed);
  for (std::size_t k = 0; k < samples; ++k)
    add("sample " + std::to_string(k + 1), sampleDeviation(u, rng));
  return cases;
}

ParameterUncertainty trajectoryUncertainty(const Trajectory& trajectory, const Map& map) {
  return trajectory.uncertainty ? *trajectory.uncertainty : map.uncertainty;
}

namespace {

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

}  // namespace

double worstReactionMargin(const ClosedLoopReport& report) {
  return worstMargins(report).reaction;
}

std::optional<RetighteningMargins> nextRetightening(const ClosedLoopReport& report,
                                                    const RetighteningMargins& previous,
                                                    std::optional<double> friction,
                                                    double tolerance, double clearance_tolerance) {
  const Shortfall worst = worstMargins(report);
  const bool reactions_short = worst.reaction < -tolerance;
  const bool friction_short = friction && worst.friction < -tolerance;
  const bool clearance_short = worst.clearance < -clearance_tolerance;
  if (!reactions_short && !friction_short && !clearance_short) return std::nullopt;
  RetighteningMargins next = previous;
  if (clearance_short)  // the tracking error's reach past the obstacles
    next.clearance_raise =
        std::min(kMaxClearanceRaise,
                 next.clearance_raise + kShortfallFactor * -worst.clearance + kClearanceStep);
  if (reactions_short)
    next.reaction_margin_raise += kShortfallFactor * std::max(0.0, -worst.reaction) + kReactionStep;
  if (friction_short) {  // the μ the worst run needed over the map's
    const double cap = kMaxFrictionShare * *friction;
    if (previous.friction_lowering >= cap) {
      // μ is as low as it goes: more load on the wheels instead, μ δ_N more of μN per wheel.
      next.reaction_margin_raise +=
          kShortfallFactor * std::max(0.0, -worst.friction) / *friction + kReactionStep;
    }
    next.friction_lowering =
        std::min(cap, next.friction_lowering +
                          kShortfallFactor * std::max(0.0, worst.friction_ratio - *friction) +
                          kFrictionStep);
  }
  return next;
}

Map withRaisedReserves(const Map& map, const RetighteningMargins& margins) {
  Map tightened = map;
  tightened.uncertainty.reaction_reserve += margins.reaction_margin_raise;
  tightened.uncertainty.clearance_reserve += margins.clearance_raise;
  if (tightened.limits.friction)
    tightened.uncertainty.friction_reserve =
        std::min(map.uncertainty.friction_reserve + margins.friction_lowering,
                 kMaxFrictionShare * *map.limits.friction);
  return tightened;
}

RobustnessReport checkRobustness(const Map& map, const Trajectory& trajectory,
                                 const RobustnessOptions& options) {
  RobustnessReport report;
  report.uncertainty =
      options.uncertainty ? *options.uncertainty : trajectoryUncertainty(trajectory, map);
  const bool box = !report.uncertainty.empty();
  if (options.open_loop && box) {
    Map boxed = map;  // the box checked, whichever block it came from
    boxed.uncertainty = report.uncertainty;
    report.open_loop = checkRobustVertices(boxed, trajectory);
  }
  if (options.closed_loop_needs_open_loop && !(report.open_loop && report.open_loop->passed()))
    return report;
  const std::vector<VehicleCase> cases =
      robustCases(trajectory.vehicle, report.uncertainty, options.samples, options.seed);
  report.vertices = box ? boxRimVertices(report.uncertainty).size() : 0;
  report.samples = box ? options.samples : 0;
  report.closed_loop = verifyClosedLoop(map, trajectory, cases, options.closed_loop);
  if (!report.closed_loop->passed)
    report.next_margins =
        nextRetightening(*report.closed_loop, options.applied_margins, map.limits.friction,
                         options.closed_loop.verification.reaction_tolerance,
                         options.closed_loop.verification.clearance_tolerance);
  return report;
}

}  // namespace omniplan
