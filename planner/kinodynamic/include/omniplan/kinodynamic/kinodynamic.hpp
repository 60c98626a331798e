#pragma once
// Kinodynamic planning with OMPL (docs/planning.md §3): state space SE(2) × R³ × margins, controls
// U ∈ [−U_max, U_max]³, RK4 propagation, validity from the margins the propagator writes into the
// state, controls sampled from the admissible polytope where the planner shows the state.
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"
#include "omniplan/kinodynamic/kinodynamic_model.hpp"

namespace omniplan {

struct KinodynamicProgress {
  double elapsed = 0;            // s, wall
  unsigned long iterations = 0;  // planner iterations so far
  bool solved = false;           // an exact solution exists
  double best_duration = 0;      // s, of the best exact solution so far (SST), when solved
};

struct KinodynamicOptions {
  std::string planner = "SST";  // SST, RRT, KPIECE1, EST, PDST
  double time_limit = 10;       // s, wall clock; the only non-deterministic stop
  unsigned long seed = 1;
  double propagation_step = 0.05;  // s, OMPL's propagation step (knot spacing of the result)
  double substep = 0.005;          // s, longest RK4 sub-step; margins are taken at each
  unsigned min_control_steps = 1;  // a control is held for [min, max] propagation steps
  unsigned max_control_steps = 20;
  double goal_bias = 0.3;  // share of samples drawn from the goal region
  // SST's control sampler sees no state: this share of its box samples is shrunk by a uniform
  // factor, so that small corrections (needed to come to rest in the goal) are common.
  double blind_fine_fraction = 0.5;
  // Where the planner shows the state: this share of the control samples steers towards the goal
  // at rest (clamped into the admissible polytope) instead of sampling the polytope.
  double goal_steering_fraction = 0.5;
  // RRT, EST, PDST: random candidates beside the steering control towards the planner's target.
  unsigned random_candidates = 2;
  // Deterministic budget. 0: none. Counted in planner iterations (termination-condition checks).
  unsigned long max_iterations = 0;
  // SST keeps improving the duration after its first exact solution, for
  // max(min_improvement_iterations, improvement_ratio × iterations to the first solution).
  double improvement_ratio = 1.0;
  unsigned long min_improvement_iterations = 20000;
  // The planner's goal region is the map's, scaled by this (< 1 leaves room for replay noise).
  double goal_tolerance_scale = 0.95;
  double goal_speed_tolerance = 0.1;     // m/s, |(v1, v2)| at a stop goal
  double goal_yaw_rate_tolerance = 0.2;  // rad/s, |θ̇| at a stop goal
  KinodynamicSlack slack;
  // SST radii in the state metric |Δ(x, y)| + 0.5 |Δθ| + velocity_weight |Δv| (m, rad, m/s).
  double selection_radius = 0.2;
  double pruning_radius = 0.1;
  double velocity_weight = 0.5;
  // A route to follow (docs/grids.md §7): points between start and goal that a map without
  // waypoints is searched through segment by segment, as through waypoints without a heading
  // or a stop (guide_tolerance m round each), each segment's positions kept within guide_corridor
  // m of the rectangle of its ends. Empty: one search over the whole map. Ignored on a map with
  // waypoints. The result has no waypoint_times: the guide is no task of the map's.
  std::vector<Eigen::Vector2d> guide;
  double guide_tolerance = 0.4;  // m
  double guide_corridor = 2.0;   // m
  // A guided segment that can backtrack gives up after this many iterations (most take a few
  // thousand; one that takes far more started from a poor state: the one before it is re-planned).
  unsigned long guide_segment_iterations = 100000;
  // Progress callback, called about every progress_interval seconds of planning.
  std::function<void(const KinodynamicProgress&)> progress;
  double progress_interval = 2.0;
};

// The "no answer" convention of every stage (docs/planning.md §1.1): a status, not a flag or an
// exception. kNoSolution is an answer, not an error: nothing reached the goal region in time.
enum class KinodynamicStatus {
  kSolved,      // an exact solution (the goal region reached)
  kNoSolution,  // none within the limits (see `approximate` for OMPL's closest approach)
};

struct KinodynamicResult {
  KinodynamicStatus status = KinodynamicStatus::kNoSolution;
  bool approximate = false;        // no exact solution, but OMPL reported an approximate one
  Trajectory trajectory;           // stage "kinodynamic", zero-order hold; set when kSolved
  std::string planner;             // canonical name
  double planning_time = 0;        // s, wall
  double first_solution_time = 0;  // s, wall (when kSolved)
  unsigned long iterations = 0;    // planner iterations run
  unsigned long first_solution_iteration = 0;
  bool stopped_by_time_limit = false;  // the wall clock, not the seed, ended the search
  double goal_distance = 0;  // planner's goal distance of the best (approximate) end state
  GoalError goal_error;      // of the trajectory's end state (of the closest approach if unsolved,
                             // to the end of the segment that failed)
  std::size_t failed_segment = 0;  // when kNoSolution: the segment (0: to the first waypoint)
  // Segment searches that started in a dead end (their tree never grew past the start) and
  // were given up early (docs/planning.md §3.3).
  std::size_t dead_ends = 0;
  std::size_t segments = 0;  // control segments of the solution
  double path_length = 0;    // m, of the solution's knots
  MotionMargins margins;     // min over the RK4 rollout of the result (slack subtracted)
};

// The planners, in order: SST (default), RRT, KPIECE1, EST, PDST.
const std::vector<std::string>& kinodynamicPlannerNames();
// Canonical name for a case-insensitive name; InputError::option("planner", ...) when unknown.
std::string canonicalPlannerName(const std::string& name);

// Plans from the map's start to its goal, segment by segment through the map's waypoints
// (docs/planning.md §3.3): each segment is its own search from where the previous one ended,
// towards the waypoint's goal region, with the segment's heading rule and keep-in and the map's
// motion limits in validity; each gets an equal share of what is left of time_limit and
// max_iterations, and seed + 7919 k. A segment before a waypoint stops at its first solution
// (the refinement retimes it). A segment that finds nothing sends the search back to plan the
// one before it again, with seed + 104729 per retry (3 retries a run; a segment whose tree is
// still its start after 20,000 iterations is a dead end, given up at once, with 10 retries of
// its own). The trajectory is the
// segments' rollouts joined, with waypoint_times the junctions. Without waypoints: one segment,
// exactly the search of before. Throws InputError for an unknown planner, an invalid start
// (footprint not clear, a task rule broken, or no admissible control) or invalid options.
// Determinism: the result depends only on (map, options, seed) unless stopped_by_time_limit,
// also with searches on several threads at once (each builds its OMPL objects in its turn).
KinodynamicResult planKinodynamic(const Map& map, const KinodynamicOptions& options = {});
// The search's state space holds every velocity up to flat-out acceleration across the map (and
// the map's caps); a start outside it is refused as InputError("map.start.v[i]", ...). The plan
// job calls this first, so that such a map is refused before any work.
void checkStartInVelocityBox(const Map& map);

// The trajectory of a control sequence (controls[k] held for durations[k]) from the map's start,
// with knots every propagation step (ZOH; the last knot repeats the last control).
Trajectory rolloutTrajectory(const KinodynamicModel& model, const std::vector<Vec3>& controls,
                             const std::vector<double>& durations, double propagation_step,
                             MotionMargins* margins = nullptr);

}  // namespace omniplan
