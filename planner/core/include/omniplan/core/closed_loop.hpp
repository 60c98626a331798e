#pragma once
// Closed-loop verification of a trajectory with its feedback (docs/feedback.md §3): the law of
// the file (omniplan/dynamics/closed_loop.hpp) drives a vehicle — the file's own, or one whose
// parameters differ — and every run is checked densely like verifyTrajectory: N_i − ε, |U_i|,
// clearance and bounds, the goal, and the tracking error.
#include <cstddef>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/dynamics/closed_loop.hpp"

namespace omniplan {

// The gains of the trajectory's time-varying LQR (docs/feedback.md §1) with `weights`.
TrajectoryFeedback computeFeedback(const Trajectory& trajectory, const TrackingWeights& weights,
                                   double voltage_reserve);
// The law's reference: knots, states, controls, gains (trajectory.feedback), U_max and the knots'
// rates for the trajectory's vehicle (the cubic reference).
// InputError("trajectory.feedback", ...) when the trajectory has none.
FeedbackReference feedbackReference(const Trajectory& trajectory);

// One vehicle to run the closed loop with.
struct VehicleCase {
  std::string label;                                    // "nominal", "vertex 3", "sample 17"
  VehicleParams params;                                 // the true vehicle
  nlohmann::json deviation = nlohmann::json::object();  // what differs from the file's, for reports
};

struct ClosedLoopOptions {
  VerificationOptions verification;   // resolution and tolerances, as verifyTrajectory's
  Vec6 initial_error = Vec6::Zero();  // measured start = states[0] + initial_error
  double tracking_tolerance = 0.05;   // m: max |position error| of the measured point
  // Called after each run with (runs done, runs in all), e.g. for progress on stderr.
  std::function<void(std::size_t, std::size_t)> progress;
};

struct ClosedLoopRun {
  std::string label;
  nlohmann::json deviation;
  bool passed = false;
  double min_reaction_margin = 0;  // min_{t,i} N_i − ε [N]
  double min_reaction_margin_time = 0;
  double max_voltage = 0;         // max |U_i| [V] (after the clamp)
  double saturated_fraction = 0;  // share of the samples with some |U_i| at U_max
  double min_clearance = 0;       // m
  // min_{t,i} μN_i − |F_i| [N]; +∞ without μ (then no "min_friction_margin" in the JSON)
  double min_friction_margin = std::numeric_limits<double>::infinity();
  // max_{t,i} |F_i| / N_i over the wheels on the ground: the μ this run needed; 0 without μ
  double max_friction_ratio = 0;
  double max_tracking_error = 0;  // m, position of the measured point against the reference
  double max_tracking_error_time = 0;
  double max_heading_error = 0;  // rad
  double goal_position_error = 0, goal_theta_error = 0, final_speed = 0, final_yaw_rate = 0;
  bool goal_reached = false;
  bool lost_contact = false;          // some N_i < 0: a wheel leaves the ground (tips)
  std::vector<Violation> violations;  // worst first, bounded by options.max_violations
  std::size_t violation_episodes = 0;

  nlohmann::json toJson() const;
};

// Per sample time of the runs: the reactions of the first case (the nominal one) and their
// min–max envelope over all cases; the tracking error of the first case and its max over all.
struct ClosedLoopBand {
  std::vector<double> t;
  std::vector<Vec3> first, low, high;                // N [N]
  std::vector<double> first_tracking, max_tracking;  // m
};

struct ClosedLoopReport {
  bool passed = false;
  std::vector<ClosedLoopRun> runs;  // in the order of the cases
  std::size_t worst = 0;            // index into runs: a failed run first, then the lowest N − ε
  std::size_t failed = 0, lost_contact = 0, below_margin = 0;
  double reaction_margin = 0, voltage_limit = 0;
  bool feedback_computed = false;  // the file had no gains: default-weight gains were used
  ClosedLoopBand band;
  ClosedLoopOptions options;

  // Totals, the worst run in full, and one line of figures per run.
  nlohmann::json toJson() const;
  std::string summaryText() const;
  // The totals and the worst run's label, deviation and figures: for a trajectory's
  // verification block and plan's summary.
  nlohmann::json summaryJson() const;
};

// The closed loop of `vehicle_case` on the map. `band` (when given) is filled (first call) or
// widened (later calls) with this run's samples.
ClosedLoopRun runClosedLoop(const Map& map, const Trajectory& trajectory,
                            const FeedbackReference& reference, const VehicleCase& vehicle_case,
                            const ClosedLoopOptions& options, ClosedLoopBand* band = nullptr);

// Every case in order; the trajectory's gains, or default-weight ones when it has none.
ClosedLoopReport verifyClosedLoop(const Map& map, const Trajectory& trajectory,
                                  const std::vector<VehicleCase>& cases,
                                  const ClosedLoopOptions& options = {});

}  // namespace omniplan
