#pragma once
// The separated Hermite–Simpson transcription behind refineTrajectory (docs/planning.md §4),
// exposed so tests can check every derivative and benchmarks can time the solver alone.
//
// Variables, in this order:
//   per interval k: knot k (x, y, θ, v1, v2, v3, U1, U2, U3), then midpoint k (x, y, θ, v1, v2,
//   v3); knot K; T (free final time; with waypoints T_0, segment 0's duration); one
//   separating-line angle φ per (point p ≥ 1, box or polygon); with waypoints, T_1 … T_{S−1}.
// Points p = 0 … 2K run knot 0, midpoint 0, knot 1, …, knot K. A midpoint's voltages are the mean
// of its knots' (U_m = (U_k + U_{k+1})/2): the voltages are linear on every interval, exactly what
// the trajectory file's linear interpolation replays. Constraints, in this order:
//   per interval k: 6 Simpson defects, then 6 Hermite (midpoint) defects;
//   per point p: reactions (3 exact, or 6 for the Theorem 2 ball), no-slip (6, when μ is set),
//     and, for p ≥ 1, one row per circle and one row per vertex of every box/polygon;
//   the goal disk at the last knot; the tangent-circle rows when asked for; one disk row per
//   waypoint knot.
#include <Eigen/Core>
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "omniplan/collocation/collocation.hpp"
#include "omniplan/core/map.hpp"

namespace omniplan {

// Variables at one collocation point: (x, y, θ, v1, v2, v3, U1, U2, U3).
using CollocationPoint = Eigen::Matrix<double, 9, 1>;

struct CollocationSetup {
  std::vector<double> interval_fractions;  // τ_k > 0 with Σ τ_k = 1: interval k lasts τ_k T
  ReactionConstraintKind condition = ReactionConstraintKind::Exact;
  double reaction_margin_extra = 0;       // N added to ε at the nodes (safety between nodes)
  double clearance_margin = 0;            // m added to the footprint radius at the nodes
  double friction_margin_extra = 0;       // N: μN_i ± F_i ≥ this at the nodes
  double goal_position_tolerance = 0.05;  // m, radius of the goal disk for the last knot
  double goal_theta = 0;                  // rad, the goal course (the representative to reach)
  double goal_theta_tolerance = 0.1;      // rad
  double control_rate_weight = 0;  // w in T + w Σ_k ‖U_{k+1} − U_k‖² / (U_max² τ_k)
  // > 0: also v1 = 0 and v3 = (Λ/R) v2 at every knot where v is free (tangent heading on the
  // circle of radius R through the start; for cross-checks with the circle profiles).
  double tangent_circle_radius = 0;
  // Per point (2K + 1 lists, or none: every obstacle everywhere), the obstacles that get
  // clearance rows there, numbered circles first, then boxes, then polygons. Leaving out the
  // obstacles far from a point keeps the NLP small; the dense verification checks them all.
  std::vector<std::vector<int>> clearance_obstacles;
  // Per point (2K + 1, or none: all in segment 0), the map segment whose heading rule and
  // keep-in polygons the point's task rows take (collocation_task_rows.hpp).
  std::vector<int> point_segments;
  // Waypoints (docs/planning.md §3.3): per interval (K, or none: one segment), the map segment it
  // belongs to, 0, 1, … S − 1 in order. Segment s has its own duration T_s; interval k of it
  // lasts (τ_k / Σ_{j∈s} τ_j) T_s, so the global fractions only say how K splits inside each
  // segment and, with the guess's T, each T_s. The objective is Σ_s T_s. The knot between two
  // segments is waypoint s's, with waypoints[s]'s rows; point_segments follows from this when
  // left empty (a waypoint knot is in the segment that ends there).
  std::vector<int> interval_segments;
  struct WaypointKnot {
    Eigen::Vector2d position = Eigen::Vector2d::Zero();
    double position_tolerance = 0.05;         // m, radius of the disk row at the knot
    bool fix_theta = false;                   // θ bounded to theta ± theta_tolerance at the knot
    double theta = 0, theta_tolerance = 0.1;  // rad (theta: the representative to reach)
    bool stop = false;                        // v = 0 at the knot
  };
  std::vector<WaypointKnot> waypoints;  // S − 1
  double min_duration = 1e-2;           // s, bounds of T
  double max_duration = 1e3;
};

// Ipopt's multipliers on one transcription: z_L, z_U per variable, λ per row.
struct CollocationDuals {
  std::vector<double> lower, upper, constraints;
  bool fits(int variables, int rows) const {
    return static_cast<int>(lower.size()) == variables &&
           static_cast<int>(upper.size()) == variables &&
           static_cast<int>(constraints.size()) == rows;
  }
};

// Multipliers in a mesh-free form, so that one solve's can start another on a different mesh
// (a mesh round's bisected one, or a finer K): per point, each row's and bound's multiplier
// per unit of its quadrature weight (Simpson: (τ_{k−1} + τ_k)/6 at a knot, 4τ_k/6 at a
// midpoint), keyed by what the row is (which wheel row, obstacle and vertex, bound); per interval
// the Simpson defects' multipliers (costates) and the Hermite ones' per τ_k.
struct MeshDuals {
  struct Entry {
    int key;
    double density;
  };
  std::vector<double> point_times;                     // s_p ∈ [0, 1]
  std::vector<std::vector<Entry>> points;              // per point, sorted by key
  std::vector<double> interval_times;                  // the intervals' midpoints
  std::vector<std::array<double, 12>> intervals;       // Simpson λ, Hermite λ / τ_k
  std::vector<double> global_rows;                     // goal, tangent-circle, waypoint rows
  std::vector<double> duration_lower, duration_upper;  // per segment duration T_s
  bool empty() const { return point_times.empty(); }
};

struct CollocationGuess {
  std::vector<CollocationPoint> points;  // 2K + 1
  double duration = 1;                   // T
  // Per point p ≥ 1 and per box/polygon (boxes first): φ. Empty: from the nearest-point
  // direction of each guess point.
  std::vector<double> separation_angles;
  // Multipliers of an earlier solve (empty: Ipopt's own start); with them, Ipopt starts from
  // warm_start_init_point.
  MeshDuals duals;
};

struct IpoptSettings {
  LinearSolverKind linear_solver = LinearSolverKind::Ldlt;
  bool ldlt_static_regularisation = true;  // see RefinementOptions
  bool ldlt_skip_doomed_trial = true;
  bool exact_hessian = true;                // false: L-BFGS ("limited-memory")
  bool finite_difference_jacobian = false;  // Ipopt's "finite-difference-values"
  int max_iterations = 3000;
  double max_cpu_time = 60;  // s of wall clock per solve (ipopt_clock.hpp)
  double tolerance = 1e-8;
  double constraint_tolerance = 1e-8;  // absolute, unscaled
  bool verbose = false;                // Ipopt's output on stdout
  std::string derivative_test;         // "", "first-order" or "second-order"
  double derivative_test_tolerance = 1e-4;
  std::string output_file;    // Ipopt's log (print level 5) is also written here
  bool user_scaling = false;  // scaling() instead of Ipopt's gradient-based scaling
  std::string options;        // more Ipopt options, one "name value" per line (ipopt.opt format)
  // Called after every Ipopt iteration (Ipopt's intermediate callback): iteration, objective,
  // primal infeasibility.
  std::function<void(int, double, double)> on_iteration;
};

struct CollocationSolution {
  SolveStatus status = SolveStatus::kFailed;
  bool solved() const { return status == SolveStatus::kConverged; }
  std::string ipopt_status;  // Ipopt's ApplicationReturnStatus name
  int iterations = 0;
  double solve_time = 0;            // s, wall clock of Ipopt's OptimizeTNLP
  double solve_cpu_time = 0;        // s, this thread's CPU time in it
  double linear_system_time = 0;    // s of it in the primal-dual system solves
  long factorizations = 0;          // ldlt only: numeric factorisations of the KKT matrix
  long skipped_factorizations = 0;  // ldlt only: δ_w = 0 trials answered without factorising
  std::string linear_solver_error;  // ldlt only: what broke down ("" if nothing did)
  double duration = 0;              // T
  double objective = 0;
  std::vector<CollocationPoint> points;
  std::vector<double> separation_angles;
  MeshDuals duals;  // at the final iterate
  // The mesh as solved: the setup's fractions with one segment, else τ_k T_s / Σ_s T_s.
  std::vector<double> interval_fractions;
  std::vector<double> segment_durations;  // T_s (one: T)
  int variables = 0, constraints = 0, jacobian_nonzeros = 0, hessian_nonzeros = 0;
};

// The NLP in plain arrays (Ipopt's TNLP calls these). Lower-triangular Hessian in triplets.
class CollocationTranscription {
 public:
  CollocationTranscription(const Map& map, const CollocationSetup& setup);
  ~CollocationTranscription();
  CollocationTranscription(const CollocationTranscription&) = delete;
  CollocationTranscription& operator=(const CollocationTranscription&) = delete;

  int intervals() const;
  int points() const { return 2 * intervals() + 1; }
  int variables() const;
  int constraints() const;
  int jacobianNonzeros() const;
  int hessianNonzeros() const;
  int durationIndex() const;  // T's variable (T_0's with waypoints); the angles follow it

  void bounds(double* x_lower, double* x_upper, double* g_lower, double* g_upper) const;
  // Ipopt's user scaling: voltages per U_max, reaction and no-slip rows per m g / 3.
  void scaling(double* x_scaling, double* g_scaling) const;
  std::vector<double> pack(const CollocationGuess& guess) const;
  // Multipliers to and from the mesh-free form (collocation_problem_duals.cpp); `fractions`: the
  // mesh as solved (CollocationSolution::interval_fractions).
  MeshDuals meshDuals(const CollocationDuals& duals, const std::vector<double>& fractions) const;
  CollocationDuals packDuals(const MeshDuals& duals) const;
  void unpack(const double* x, CollocationSolution& solution) const;

  double objective(const double* x) const;
  void objectiveGradient(const double* x, double* gradient) const;
  void constraintValues(const double* x, double* g) const;
  void jacobianStructure(int* rows, int* cols) const;
  void jacobianValues(const double* x, double* values) const;
  void hessianStructure(int* rows, int* cols) const;
  // σ ∇²f + Σ λ_j ∇²g_j, lower triangle, in the order of hessianStructure.
  void hessianValues(const double* x, double objective_factor, const double* multipliers,
                     double* values) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The segment of every point (2K + 1) from the segment of every interval: a midpoint is in its
// interval's, a knot in the one that ends there (knot 0 in segment 0).
std::vector<int> pointSegmentsOf(const std::vector<int>& interval_segments);

// Solves the transcription with Ipopt from the guess.
// s of CPU time this thread has used: the refinement's timings that hold on a shared machine.
double threadCpuSeconds();

CollocationSolution solveCollocation(const Map& map, const CollocationSetup& setup,
                                     const CollocationGuess& guess, const IpoptSettings& ipopt);

// Signed distance from S at `position` to obstacle o, numbered as in CollocationSetup (circles,
// then boxes, then polygons).
double obstacleDistance(const Map& map, int o, const Eigen::Vector2d& position);

// Whether every obstacle within `band` of the footprint at `position` has clearance rows at every
// point of [first_point, last_point] of `selection` (false when none is that near). The
// refinement asks this of a clearance violation of the replay: covered, it is the mesh's (between
// nodes) and a finer mesh fixes it; not covered, the answer may run through a left-out obstacle
// and the refinement solves again from the first guess with every obstacle. Within `band` of an
// occupancy grid's blocked cells the point is covered: the grid's row is at every point.
bool clearanceRowsCover(const Map& map, const std::vector<std::vector<int>>& selection,
                        const Eigen::Vector2d& position, int first_point, int last_point,
                        double band);

// Right-hand side of (x, y, θ, v) for point variables z: (ẋ, ẏ, θ̇, v̇).
Eigen::Matrix<double, 6, 1> collocationDynamics(const Vehicle& vehicle, const CollocationPoint& z);

}  // namespace omniplan
