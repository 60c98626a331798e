#include "omniplan/core/closed_loop.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"
#include "replay_extremes.hpp"

namespace omniplan {

using nlohmann::json;

TrajectoryFeedback computeFeedback(const Trajectory& tr, const TrackingWeights& weights,
                                   double voltage_reserve) {
  if (!(std::isfinite(voltage_reserve) && voltage_reserve >= 0))
    throw InputError("feedback.voltage_reserve", "must be a finite number >= 0");
  TrajectoryFeedback feedback;
  feedback.gains = trackingGains(Vehicle(tr.vehicle), tr.t, tr.states, tr.controls, weights);
  feedback.voltage_reserve = voltage_reserve;
  feedback.weights = weights;
  return feedback;
}

FeedbackReference feedbackReference(const Trajectory& tr) {
  if (!tr.feedback) throw InputError("trajectory.feedback", "the trajectory has no feedback gains");
  FeedbackReference r;
  r.t = tr.t;
  r.states = tr.states;
  r.controls = tr.controls;
  r.gains = tr.feedback->gains;
  r.voltage_limit = tr.voltage_limit;
  r.hold_controls = tr.control_interpolation == ControlInterpolation::ZeroOrderHold;
  validate(r);
  setKnotRates(Vehicle(tr.vehicle), r);
  return r;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The centre of mass S in the platform frame (ξ, η) relative to the platform centre Q.
Eigen::Vector2d centreOfMass(const VehicleParams& p) {
  return {p.com_offset_xi, p.com_offset};  // (Δ_ξ, Δ_η)
}

// Where the file's vehicle has its centre of mass, on the true vehicle's body, relative to the
// true centre of mass; with the file's Λ for the measured v3.
MeasuredPoint filePoint(const VehicleParams& file_vehicle, const VehicleParams& true_vehicle) {
  return {centreOfMass(file_vehicle) - centreOfMass(true_vehicle),
          std::sqrt(file_vehicle.yaw_inertia)};
}

void widen(ClosedLoopBand& band, std::size_t j, double t, const Vec3& N, double tracking,
           bool first_run) {
  if (first_run) {
    band.t.push_back(t);
    band.first.push_back(N);
    band.low.push_back(N);
    band.high.push_back(N);
    band.first_tracking.push_back(tracking);
    band.max_tracking.push_back(tracking);
    return;
  }
  if (j >= band.t.size()) return;  // every run samples the same grid; a longer one adds nothing
  band.low[j] = band.low[j].cwiseMin(N);
  band.high[j] = band.high[j].cwiseMax(N);
  band.max_tracking[j] = std::max(band.max_tracking[j], tracking);
}

}  // namespace

ClosedLoopRun runClosedLoop(const Map& map, const Trajectory& tr,
                            const FeedbackReference& reference, const VehicleCase& vehicle_case,
                            const ClosedLoopOptions& options, ClosedLoopBand* band) {
  const Vehicle vehicle(vehicle_case.params);
  const MeasuredPoint point = filePoint(tr.vehicle, vehicle_case.params);
  const VerificationOptions& vo = options.verification;
  SimulationOptions sim;
  sim.sample_interval = vo.resolution;
  const SimulationResult result =
      simulateClosedLoop(vehicle, reference, point, tr.states.front() + options.initial_error, sim);

  ClosedLoopRun run;
  run.label = vehicle_case.label;
  run.deviation = vehicle_case.deviation;
  const ClearanceCondition clearance = clearanceCondition(map);
  std::vector<Violation> episodes;
  ReplayChecks checks(vehicle, map.limits.reaction_margin, map.limits.voltage, map.limits.friction,
                      &clearance, vo, &episodes);
  // The tracking error over its tolerance is this check's "deviation" from the stored states.
  ViolationEpisodes tracking_track(ViolationKind::kDeviation, &episodes);
  const bool first_run = band && band->t.empty();
  std::size_t saturated = 0;
  double min_reaction = kInf;
  Vec6 end = Vec6::Zero();
  for (std::size_t j = 0; j < result.t.size(); ++j) {
    const double t = result.t[j];
    const Vec6 true_state = result.states[j].head<6>();
    const Vec6 measured = measuredState(true_state, vehicle.lambda(), point);
    const Vec3& U = result.controls[j];
    // Reactions from the true vehicle's own state; the footprint is the body's, centred where
    // the file's vehicle has its centre of mass.
    const Vec3 v = true_state.tail<3>();
    checks.sample(t, measured.head<2>(), v, U);
    const Vec3 N = reactions(vehicle, v, U);
    min_reaction = std::min(min_reaction, N.minCoeff());
    if (map.limits.friction) {
      const Vec3 F = traction(vehicle, v, U);
      for (int i = 0; i < 3; ++i)
        if (N(i) > 0)
          run.max_friction_ratio = std::max(run.max_friction_ratio, std::abs(F(i)) / N(i));
    }
    if (U.cwiseAbs().maxCoeff() >= map.limits.voltage * (1 - 1e-12)) ++saturated;
    const Vec6 e = trackingError(referenceAt(reference, t).state, measured);
    const double position_error = e.head<2>().norm();
    if (position_error > run.max_tracking_error) {
      run.max_tracking_error = position_error;
      run.max_tracking_error_time = t;
    }
    run.max_heading_error = std::max(run.max_heading_error, std::abs(e(2)));
    tracking_track.sample(t, position_error - options.tracking_tolerance, 0);
    if (band) widen(*band, j, t, N, position_error, first_run);
    end = measured;
  }
  checks.close();
  tracking_track.close();
  copyReplayExtremes(checks.extremes(), run);
  run.saturated_fraction =
      result.t.empty() ? 0 : static_cast<double>(saturated) / static_cast<double>(result.t.size());
  run.lost_contact = min_reaction < 0;

  // The goal, at the measured point at the end.
  const GoalCheck goal = checkGoal(map, end, point.lambda, tr.t.back(), vo, episodes);
  run.goal_position_error = goal.position_error;
  run.goal_theta_error = goal.theta_error;
  run.final_speed = goal.final_speed;
  run.final_yaw_rate = goal.final_yaw_rate;
  run.goal_reached = goal.reached;

  run.violation_episodes = episodes.size();
  keepWorst(episodes, vo.max_violations);
  run.violations = std::move(episodes);
  run.passed = run.violation_episodes == 0;
  return run;
}

ClosedLoopReport verifyClosedLoop(const Map& map, const Trajectory& tr,
                                  const std::vector<VehicleCase>& cases,
                                  const ClosedLoopOptions& options) {
  input_ranges::positiveNumber(options.tracking_tolerance, InputField::option("tracking_tolerance"),
                               "metres");
  if (!options.initial_error.allFinite())
    throw InputError::option("initial_error", "must be finite");
  ClosedLoopReport report;
  report.options = options;
  report.reaction_margin = map.limits.reaction_margin;
  report.voltage_limit = map.limits.voltage;
  Trajectory with_gains = tr;
  if (!with_gains.feedback) {
    with_gains.feedback = computeFeedback(tr, TrackingWeights{}, 0);
    report.feedback_computed = true;
  }
  const FeedbackReference reference = feedbackReference(with_gains);
  for (const VehicleCase& c : cases) {
    report.runs.push_back(runClosedLoop(map, with_gains, reference, c, options, &report.band));
    const ClosedLoopRun& run = report.runs.back();
    report.failed += run.passed ? 0 : 1;
    report.lost_contact += run.lost_contact ? 1 : 0;
    report.below_margin += run.min_reaction_margin < -options.verification.reaction_tolerance;
    const ClosedLoopRun& worst = report.runs[report.worst];
    if ((!run.passed && worst.passed) ||
        (run.passed == worst.passed && run.min_reaction_margin < worst.min_reaction_margin))
      report.worst = report.runs.size() - 1;
    if (options.progress) options.progress(report.runs.size(), cases.size());
  }
  report.passed = !report.runs.empty() && report.failed == 0;
  return report;
}

json ClosedLoopRun::toJson() const {
  json j = {{"label", label},
            {"deviation", deviation},
            {"passed", passed},
            {"min_reaction_margin", min_reaction_margin},
            {"min_reaction_margin_time", min_reaction_margin_time},
            {"lost_contact", lost_contact},
            {"max_voltage", max_voltage},
            {"saturated_fraction", saturated_fraction},
            {"min_clearance", min_clearance},
            {"max_tracking_error", max_tracking_error},
            {"max_tracking_error_time", max_tracking_error_time},
            {"max_heading_error", max_heading_error},
            {"goal_reached", goal_reached},
            {"goal_position_error", goal_position_error},
            {"goal_theta_error", goal_theta_error},
            {"final_speed", final_speed},
            {"final_yaw_rate", final_yaw_rate},
            {"violation_episodes", violation_episodes},
            {"violations", violationsToJson(violations)}};
  if (std::isfinite(min_friction_margin)) {
    j["min_friction_margin"] = min_friction_margin;
    j["max_friction_ratio"] = max_friction_ratio;
  }
  return j;
}

json ClosedLoopReport::toJson() const {
  json figures = json::array();
  for (const ClosedLoopRun& run : runs)
    figures.push_back({{"label", run.label},
                       {"passed", run.passed},
                       {"min_reaction_margin", run.min_reaction_margin},
                       {"max_tracking_error", run.max_tracking_error},
                       {"lost_contact", run.lost_contact}});
  return {{"passed", passed},
          {"runs", runs.size()},
          {"failed", failed},
          {"lost_contact", lost_contact},
          {"below_margin", below_margin},
          {"reaction_margin", reaction_margin},
          {"voltage_limit", voltage_limit},
          {"feedback_computed", feedback_computed},
          {"tracking_tolerance", options.tracking_tolerance},
          {"resolution", options.verification.resolution},
          {"initial_error",
           std::vector<double>(options.initial_error.data(), options.initial_error.data() + 6)},
          {"worst", runs.empty() ? json(nullptr) : runs[worst].toJson()},
          {"nominal", runs.empty() ? json(nullptr) : runs.front().toJson()},
          {"all", figures}};
}

json ClosedLoopReport::summaryJson() const {
  json worst_run = nullptr;
  if (!runs.empty()) {
    const ClosedLoopRun& r = runs[worst];
    worst_run = {{"label", r.label},
                 {"deviation", r.deviation},
                 {"passed", r.passed},
                 {"min_reaction_margin", r.min_reaction_margin},
                 {"min_reaction_margin_time", r.min_reaction_margin_time},
                 {"max_voltage", r.max_voltage},
                 {"max_tracking_error", r.max_tracking_error},
                 {"min_clearance", r.min_clearance},
                 {"goal_reached", r.goal_reached}};
  }
  return {{"passed", passed},
          {"runs", runs.size()},
          {"failed", failed},
          {"lost_contact", lost_contact},
          {"below_margin", below_margin},
          {"tracking_tolerance", options.tracking_tolerance},
          {"worst", worst_run}};
}

std::string ClosedLoopReport::summaryText() const {
  std::string out =
      fmt::format("closed loop: {} ({} runs: {} failed, {} below the margin, {} lose contact)\n",
                  passed ? "passed" : "FAILED", runs.size(), failed, below_margin, lost_contact);
  if (feedback_computed) out += "  the file has no gains: default-weight LQR gains used\n";
  auto line = [&](const char* what, const ClosedLoopRun& r) {
    return fmt::format(
        "  {:<8} {:<12} min N_i - eps {:.4g} N at {:.4g} s, max |U_i| {:.4g} V, tracking {:.3g} "
        "mm, "
        "clearance {:.4g} m, goal {}{}\n",
        what, r.label, r.min_reaction_margin, r.min_reaction_margin_time, r.max_voltage,
        r.max_tracking_error * 1e3, r.min_clearance, r.goal_reached ? "reached" : "NOT reached",
        r.passed ? "" : " (FAILED)");
  };
  if (!runs.empty()) {
    out += line("nominal", runs.front());
    out += line("worst", runs[worst]);
    for (const Violation& v : runs[worst].violations)
      out += fmt::format("    violation: {} by {:.4g} at t = {:.4g} s\n", violationName(v.what),
                         v.amount, v.t);
  }
  return out;
}

}  // namespace omniplan
