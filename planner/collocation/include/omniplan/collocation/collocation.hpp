#pragma once
// Minimum-time refinement by Hermite–Simpson direct collocation with Ipopt (docs/planning.md §4).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "omniplan/core/map.hpp"
#include "omniplan/core/robustness.hpp"
#include "omniplan/core/trajectory.hpp"
#include "omniplan/core/verify.hpp"

namespace omniplan {

enum class ReactionConstraintKind { Exact, Ball };  // Theorem 1, or the Theorem 2 ball

// How the initial trajectory becomes the first guess.
enum class InitialGuessKind {
  Shortcut,   // its route shortcut and smoothed with ≥ 1 cm clearance, then retimed as Retimed
              // (default; docs/planning.md §4)
  Retimed,    // its route (positions along arc length), retimed rest-to-rest, the course turned
              // the short way to the goal's, voltages by inverse dynamics
  Resampled,  // its states and voltages as they are, sampled at the collocation points; the goal
              // course is the representative nearest its final (unwrapped) course
};

// The linear solver of Ipopt's primal-dual (KKT) systems.
enum class LinearSolverKind {
  Ldlt,   // our simplicial LDLᵀ with AMD ordering behind Ipopt's MA27 hook (default; README
          // "Refinement: the KKT factorisation")
  Mumps,  // the MUMPS that Debian's Ipopt ships
};
const char* linearSolverName(LinearSolverKind kind);  // "ldlt", "mumps"
// "ldlt" or "mumps"; throws InputError(`field`, ...) otherwise.
LinearSolverKind parseLinearSolver(const std::string& name, const std::string& field);
// "shortcut" / "route" / "resampled" (InputError(field, ...) for anything else).
InitialGuessKind parseInitialGuess(const std::string& name, const std::string& field);

// How one Ipopt solve ended, as far as the refinement tells endings apart (Ipopt's own status
// stays as text in ipopt_status, for the outputs).
enum class SolveStatus {
  kConverged,       // Solve_Succeeded or Solved_To_Acceptable_Level
  kTimeLimit,       // Maximum_CpuTime_Exceeded
  kIterationLimit,  // Maximum_Iterations_Exceeded
  kStopped,         // User_Requested_Stop
  kFailed,          // any other status
};
const char* solveStatusName(SolveStatus status);  // "converged", "time limit", ...

// How a refinement ended.
enum class RefinementStatus {
  kVerified,        // a refined trajectory passed verification
  kNotVerified,     // Ipopt converged, but no round's trajectory passed verification
  kTimeLimit,       // the last solve's max_cpu_time, or time_limit before a round, ran out
  kIterationLimit,  // the last solve reached max_iterations
  kIpoptFailed,     // the last solve ended otherwise (Ipopt refusing its options too)
};
const char* refinementStatusName(RefinementStatus status);  // "verified", "not verified", ...

// Where a running refinement is (RefinementOptions::progress).
struct RefinementProgress {
  double elapsed = 0;  // s, wall, since the refinement began
  int round = 0;       // mesh round (0: the first solve)
  bool coarse_start =
      false;             // the coarse solve before round 0 (RefinementOptions::coarse_intervals)
  int intervals = 0;     // K of this round's mesh
  int iterations = 0;    // Ipopt iterations of this round so far
  double objective = 0;  // Ipopt's objective: T (s) plus the small control-rate term
  double infeasibility = 0;  // Ipopt's primal infeasibility (largest scaled constraint violation)
};

struct RefinementOptions {
  int intervals = 100;  // K (with nodes_from_route: of a short route)
  // K from the route (docs/planning.md §4, "Node count"): intervals, coarse_intervals and
  // max_cpu_time grown by nodeScale of the first guess's route (node_count.hpp); a short route
  // keeps them as they are.
  bool nodes_from_route = false;
  InitialGuessKind initial_guess = InitialGuessKind::Shortcut;
  ReactionConstraintKind condition = ReactionConstraintKind::Exact;
  bool exact_hessian = true;          // false: L-BFGS
  int max_mesh_rounds = 4;            // verification-driven mesh refinement rounds
  int max_iterations = 3000;          // Ipopt iterations per solve
  double max_cpu_time = 60;           // s of wall clock per solve (ipopt_clock.hpp)
  double time_limit = 120;            // s for the whole refinement, every round (0: none)
  double control_rate_weight = 1e-6;  // control-rate regularisation (effect: docs/planning.md §9.2)
  bool verbose = false;               // Ipopt's own output
  bool user_scaling = false;          // Ipopt user scaling (see collocation_problem.hpp)
  // A solve that fails with ldlt is retried once with MUMPS (RefinementResult::mumps_fallback).
  LinearSolverKind linear_solver = LinearSolverKind::Ldlt;
  // ldlt's two departures from a plain LDLᵀ (docs/kkt.md): −1e-8 on pivots
  // whose diagonal entry is ≤ 0, and the δ_w = 0 trial skipped after two rejections in a row.
  bool ldlt_static_regularisation = true;
  bool ldlt_skip_doomed_trial = true;
  // The first solve starts from this coarser mesh's answer (states, voltages, T and Ipopt's
  // multipliers interpolated; docs/planning.md §4): 0, or ≥ intervals, or a map with waypoints:
  // from the first guess directly.
  int coarse_intervals = 30;
  // A re-solve (after the coarse start or a mesh round) starts from the last solve's
  // multipliers as well as its answer (false: from its answer only, Ipopt's own multipliers).
  bool warm_start_multipliers = true;
  // Ipopt options of the mesh rounds' re-solves: a small barrier, and the start pushed only a
  // little off its bounds, so Ipopt stays next to the answer instead of rediscovering the active
  // set.
  std::string warm_start_ipopt_options =
      "mu_strategy monotone\nmu_init 1e-5\nbound_push 1e-6\nbound_frac 1e-6\n"
      "warm_start_bound_push 1e-3\nwarm_start_mult_bound_push 1e-3\n"
      "warm_start_slack_bound_push 1e-3";
  // Ipopt options of the first round's solve after the coarse start (with the multipliers):
  // none, so the refinement's own adaptive barrier and Ipopt's warm-start pushes (1e-3).
  std::string coarse_start_ipopt_options;
  std::string ipopt_options;       // more Ipopt options, "name value" per line
  std::string ldlt_ipopt_options;  // more still, for the ldlt solves only (not a MUMPS retry)
  bool finite_difference_jacobian = false;  // for benchmarks: Ipopt's FD Jacobian instead
  double max_duration = 0;                  // s, upper bound on T (0: 10 × the initial duration)
  double reaction_margin_extra = 0.005;     // N added to ε (and to μN ± F ≥ 0) at the nodes
  double clearance_margin = 0.001;          // m added to the footprint at the nodes
  // m: clearance rows only for obstacles this near the guess's footprint around each point
  // (0: every obstacle at every point). After a clearance violation, every obstacle.
  double clearance_window = 1.0;
  // Path constraint hook: > 0 holds the vehicle on the tangent-heading circle of this radius
  // through the start (v1 = 0, v3 = (Λ/R) v2); see collocation_circle.hpp.
  double tangent_circle_radius = 0;
  VerificationOptions verification;
  // Called from Ipopt's iterations at most every progress_interval seconds (0: every iteration).
  std::function<void(const RefinementProgress&)> progress;
  double progress_interval = 2.0;
};

// One solve and its verification.
struct RefinementRound {
  int intervals = 0;  // K of this round's mesh
  SolveStatus status = SolveStatus::kFailed;
  std::string ipopt_status;   // Ipopt's ApplicationReturnStatus, as text
  std::string linear_solver;  // of this solve: "ldlt" or "mumps"
  // Non-empty: this round's ldlt solve failed (Ipopt's status, and the factorisation's own
  // message if it broke down) and the figures here are of its MUMPS retry.
  std::string ldlt_failure;
  int iterations = 0;
  double ipopt_time = 0;               // s, wall
  double ipopt_cpu_time = 0;           // s, this thread's CPU time in the same solve
  double linear_system_time = 0;       // s of it in Ipopt's primal-dual system solves
  long factorizations = 0;             // ldlt: numeric factorisations (0 with MUMPS: not counted)
  long skipped_factorizations = 0;     // ldlt: δ_w = 0 trials answered without factorising
  int variables = 0, constraints = 0;  // of this round's NLP
  double duration = 0;                 // T found
  bool verified = false;
  std::string worst_violation;  // what of the worst violation ("" when verified)
  double worst_amount = 0;
};

struct RefinementResult {
  RefinementStatus status = RefinementStatus::kIpoptFailed;
  bool success() const { return status == RefinementStatus::kVerified; }
  std::string ipopt_status;  // Ipopt's ApplicationReturnStatus of the last solve, as text
  std::string message;       // why it failed (empty on success)
  Trajectory trajectory;     // stage "refined", linear controls (valid when success)
  VerificationReport verification;
  int mesh_rounds = 0;
  std::string linear_solver;    // of the last solve: "ldlt" or "mumps"
  bool mumps_fallback = false;  // an ldlt solve failed and was retried with MUMPS (once)
  std::string fallback_reason;  // why (the ldlt solve's status and message)
  int iterations = 0;           // total Ipopt iterations, a failed ldlt solve's included
  double solve_time = 0;        // s, wall
  double cpu_time = 0;          // s, this thread's CPU time over the same span (load-independent)
  double active_fraction = 0;   // fraction of nodes with min_i N_i − ε < 0.05 N
  std::vector<RefinementRound> rounds;  // the solves at `intervals`, each with its verification
  // The coarse solve the first round started from (RefinementOptions::coarse_intervals), when
  // there was one; not verified. A failed one leaves the first round to start from the guess.
  std::optional<RefinementRound> coarse_start;
  // s, wall: from the start of the refinement to its first solution at `intervals` (the coarse
  // start's solve and the first round's).
  double firstSolveTime() const {
    return (coarse_start ? coarse_start->ipopt_time : 0.0) +
           (rounds.empty() ? 0.0 : rounds.front().ipopt_time);
  }
  double firstSolveCpuTime() const {
    return (coarse_start ? coarse_start->ipopt_cpu_time : 0.0) +
           (rounds.empty() ? 0.0 : rounds.front().ipopt_cpu_time);
  }
  // With an uncertainty block in the map: the rows were robust (docs/robust.md), and this is the
  // open-loop check of the refined trajectory at the box's corners (when success).
  std::optional<RobustVertexReport> robust;
};

RefinementResult refineTrajectory(const Map& map, const Trajectory& initial,
                                  const RefinementOptions& options = {});

}  // namespace omniplan
