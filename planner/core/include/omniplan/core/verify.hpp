#pragma once
// Dense verification of a trajectory: replay its controls with the adaptive integrator from its
// start state and check every constraint at ≥ 1 ms resolution. ReplayChecks, the per-sample
// checks, is shared with the profile stage's verifyProfile.
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "omniplan/constraints/clearance.hpp"
#include "omniplan/constraints/no_slip_condition.hpp"
#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/constraints/voltage_box.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"

namespace omniplan {

// Tolerances of both replay verifiers (verifyProfile reads resolution and the reaction, voltage
// and friction tolerances; it has no map, hence no clearance, goal, start or deviation checks).
struct VerificationOptions {
  double resolution = 1e-3;                 // s between checks
  double reaction_tolerance = 0.01;         // N: N_i − ε ≥ −tol
  double clearance_tolerance = 1e-3;        // m
  double voltage_tolerance = 1e-6;          // V
  double friction_tolerance = 0.01;         // N: μN_i − |F_i| ≥ −tol
  double stop_speed_tolerance = 0.1;        // m/s: |(v1, v2)| at the end when goal.stop
  double stop_yaw_rate_tolerance = 0.2;     // rad/s: |θ̇| = |v3|/Λ at the end when goal.stop
  double state_deviation_tolerance = 0.05;  // max |replay − stored| at the knots (∞-norm)
  double start_tolerance = 1e-6;            // states[0] vs the map's start (∞-norm)
  std::size_t max_violations = 20;          // episodes kept in the report, worst first
  // The task checks (docs/formats.md §2.3): quantity − limit ≤ tol, heading error − rule's
  // tolerance ≤ tol; keep-in uses clearance_tolerance, waypoint stops the stop tolerances.
  double speed_tolerance = 0.01;            // m/s
  double yaw_rate_tolerance = 0.01;         // rad/s
  double acceleration_tolerance = 0.05;     // m/s²
  double yaw_acceleration_tolerance = 0.1;  // rad/s²
  double heading_tolerance = 0.01;          // rad
};

// Which check failed.
enum class ViolationKind {
  kReaction,         // N_i − ε below 0
  kClearance,        // footprint into an obstacle
  kVoltage,          // |U_i| above U_max
  kBounds,           // footprint out of the map's bounds
  kFriction,         // μN_i − |F_i| below 0
  kGoalPosition,     // the replay ends outside the goal disk
  kGoalTheta,        // ... off the goal course
  kGoalSpeed,        // ... moving, when goal.stop
  kGoalYawRate,      // ... turning, when goal.stop
  kDeviation,        // replay vs stored states at the knots
  kStart,            // states[0] is not the map's start
  kVehicle,          // the trajectory's vehicle is not the map's
  kSpeed,            // speed of S above limits.max_speed
  kYawRate,          // |θ̇| above limits.max_yaw_rate
  kAcceleration,     // |acceleration of S| above limits.max_acceleration
  kYawAcceleration,  // |θ̈| above limits.max_yaw_acceleration
  kHeading,          // the segment's heading rule off by more than its tolerance
  kKeepIn,           // footprint out of the segment's keep-in polygons
  kWaypoint,         // a waypoint passed farther than its position tolerance
  kWaypointOrder,    // waypoints not passed in order
  kWaypointTheta,    // ... off its heading
  kWaypointStop,     // ... moving or turning, when it says stop
};

// The text form in reports and trajectory files ("reaction", "goal_position", ...).
const char* violationName(ViolationKind kind);

// One episode of a violated check: consecutive samples where the same check fails.
struct Violation {
  double t;            // s, where it is worst
  ViolationKind what;  // written as violationName(what)
  double amount;       // by how much (positive), at t, in the check's unit (N, m, V, rad, ...)
  double t_start = 0, t_end = 0;  // first and last failing sample of the episode
};

// The goal at an end state: its errors, and each failed check appended to `episodes` at t_end.
struct GoalCheck {
  double position_error = 0, theta_error = 0;  // m, rad
  double final_speed = 0, final_yaw_rate = 0;  // |(v1, v2)| [m/s], |v3|/Λ [rad/s]
  bool reached = false;
};
GoalCheck checkGoal(const Map& map, const PlanarState& end, double lambda, double t_end,
                    const VerificationOptions& options, std::vector<Violation>& episodes);

// The episodes as the reports write them: [{"t", "what", "amount", "t_start", "t_end"}, ...].
nlohmann::json violationsToJson(const std::vector<Violation>& violations);
// Sorts the episodes worst first (largest amount; stable) and keeps at most `max` of them.
void keepWorst(std::vector<Violation>& episodes, std::size_t max);

// Groups consecutive failing samples of one check into episodes, each with its worst point.
class ViolationEpisodes {
 public:
  ViolationEpisodes(ViolationKind what, std::vector<Violation>* out) : what_(what), out_(out) {}
  // `deficit` > tolerance fails (deficit = how far the constraint is violated, ≤ 0 when held).
  void sample(double t, double deficit, double tolerance);
  // Appends the open episode, if any, to `out` (when given).
  void close();

 private:
  ViolationKind what_;
  std::vector<Violation>* out_;
  bool open_ = false;
  Violation current_{0, ViolationKind::kReaction, 0};
};

// Extremes over the samples of a replay, each with the time where it is reached (the first one).
struct ReplayExtremes {
  double min_reaction_margin = std::numeric_limits<double>::infinity();  // min_i N_i − ε [N]
  double min_reaction_margin_time = 0;
  double max_voltage = 0;  // max_i |U_i| [V]
  double max_voltage_time = 0;
  double min_friction_margin = std::numeric_limits<double>::infinity();  // min μN_i − |F_i| [N]
  double min_friction_margin_time = 0;
  double min_clearance = std::numeric_limits<double>::infinity();  // obstacles and bounds [m]
  double min_clearance_time = 0;
  std::size_t checks = 0;  // samples checked
};

// The checks of one replayed sample, in this order: N_i − ε ≥ −tol, |U_i| ≤ U_max + tol, the
// footprint clearance to obstacles and to the bounds ≥ −tol (when a ClearanceCondition is given),
// μN_i − |F_i| ≥ −tol (when μ is given). Consecutive failing samples of one check make an episode,
// appended to `episodes` (when given) as it closes.
class ReplayChecks {
 public:
  ReplayChecks(const Vehicle& vehicle, double reaction_margin, double voltage_limit,
               std::optional<double> friction, const ClearanceCondition* clearance,
               const VerificationOptions& options, std::vector<Violation>* episodes);
  void sample(double t, const Eigen::Vector2d& position, const Vec3& v, const Vec3& U);
  // Closes the open episodes (reaction, voltage, clearance, bounds, friction).
  void close();

  const ReplayExtremes& extremes() const { return extremes_; }
  bool frictionChecked() const { return friction_.has_value(); }
  // The dynamic limits hold at every sample within tolerance: reaction, voltage (an infinite
  // U_max is not checked) and friction.
  bool dynamicsWithinTolerance() const;

 private:
  ReactionCondition reaction_;
  VoltageBox voltage_;
  std::optional<NoSlipCondition> friction_;
  const ClearanceCondition* clearance_;
  VerificationOptions options_;
  ReplayExtremes extremes_;
  ViolationEpisodes reaction_track_, voltage_track_, clearance_track_, bounds_track_,
      friction_track_;
};

// Figures of the task checks (verify_tasks.cpp), for maps that are not a single move.
struct TaskFigures {
  std::vector<double> waypoint_times;  // s, the passage of each waypoint
  double max_waypoint_position_excess = -std::numeric_limits<double>::infinity();  // m
  // Peak speed of S, |θ̇|, |acceleration of S|, |θ̈| (MotionLimitKind order), and where.
  double peak[4] = {0, 0, 0, 0};
  double peak_time[4] = {0, 0, 0, 0};
  double max_heading_excess = -std::numeric_limits<double>::infinity();  // rad, error − tol
  double max_heading_excess_time = 0;
  double min_keep_in_margin = std::numeric_limits<double>::infinity();  // m
  double min_keep_in_margin_time = 0;
  nlohmann::json toJson() const;
};

struct VerificationReport {
  bool passed = false;
  double min_reaction_margin = 0;  // min over t, i of N_i − ε [N] (replayed)
  double min_reaction_margin_time = 0;
  double min_friction_margin = 0;  // min μN_i − |F_i| when friction is set
  double max_voltage = 0;          // max |U_i|
  double min_clearance = 0;        // min signed distance footprint–obstacles/bounds [m]
  double goal_position_error = 0;  // m, at the end of the replay
  double goal_theta_error = 0;     // rad
  double final_speed = 0;          // |(v1, v2)| at the end [m/s]
  double final_yaw_rate = 0;       // |θ̇| at the end [rad/s]
  bool goal_reached = false;
  double max_state_deviation = 0;     // replay vs stored states at the knots
  std::size_t checks = 0;             // number of dense checks made
  std::vector<Violation> violations;  // worst first, bounded in number

  // Added by the implementation: where the extremes are, the settings used, and totals.
  double min_friction_margin_time = 0, max_voltage_time = 0, min_clearance_time = 0;
  bool friction_checked = false;  // map.limits.friction was set
  double max_state_deviation_time = 0;
  double resolution = 0;                       // s, the largest spacing of the checks
  double reaction_margin = 0;                  // ε used (the map's)
  double voltage_limit = 0;                    // U_max used (the map's)
  double friction = 0;                         // μ used, when friction_checked
  double duration = 0;                         // s
  std::size_t violation_episodes = 0;          // before truncation to the report's bound
  std::optional<double> first_violation_time;  // earliest failing sample
  VerificationOptions options;                 // tolerances used
  bool tasks_checked = false;                  // the map is not a single move (isSingleMove)
  TaskFigures tasks;

  nlohmann::json toJson() const;
  nlohmann::json singleMoveJson() const;  // toJson() without the task figures
  // A few lines for a person: pass/fail, the figures with their limits, the worst violations.
  std::string summaryText() const;
};

// The dense open-loop replay of a trajectory's controls from states[0] (χ starts at 0), one
// simulate() call per knot interval so that every knot is a sample. Samples at knots appear twice:
// as the end of interval k with its left control (ZOH: controls[k]) and as the start of
// interval k + 1. `controls[j]` is the control acting at sample j on its interval.
struct Replay {
  std::vector<double> t;
  std::vector<PlanarState> states;
  std::vector<Vec3> controls;
  std::vector<PlanarState> knot_states;  // replayed state at each t[k] of the trajectory
};
Replay replayTrajectory(const Vehicle& vehicle, const Trajectory& trajectory, double resolution);

VerificationReport verifyTrajectory(const Map& map, const Trajectory& trajectory,
                                    const VerificationOptions& options = {});

}  // namespace omniplan
