// refineTrajectory: solve the Hermite–Simpson NLP from the first guess, verify the written
// knots by dense replay, and let the mesh policy (mesh_policy.hpp) say what the next round
// solves, until verification passes or the rounds or the time run out.
#include "omniplan/collocation/collocation.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "collocation_problem.hpp"
#include "initial_guess.hpp"
#include "mesh.hpp"
#include "mesh_policy.hpp"
#include "omniplan/collocation/node_count.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"

namespace omniplan {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void checkRefinementInput(const Map& map, const Trajectory& initial,
                          const RefinementOptions& options) {
  if (!map.vehicle) throw InputError("map.vehicle", "missing");
  if (options.intervals < 1) throw InputError("refinement.intervals", "must be at least 1");
  if (options.max_mesh_rounds < 0)
    throw InputError("refinement.max_mesh_rounds", "must be at least 0");
  if (initial.t.size() < 2 || initial.states.size() != initial.t.size() || initial.controls.empty())
    throw InputError("trajectory", "needs at least two knots with states and controls");
  if (!(initial.duration() > 0)) throw InputError("trajectory.t", "duration must be > 0");
}

// The waypoints' rows as the refinement asks them: like the goal's, the inner half of each
// tolerance (the replay drifts from the knots), the heading's representative nearest the guess's.
std::vector<CollocationSetup::WaypointKnot> waypointKnots(const Map& map, const FirstGuess& first) {
  std::vector<CollocationSetup::WaypointKnot> knots;
  const std::vector<int>& segments = first.interval_segments;
  for (std::size_t k = 1; k < segments.size(); ++k) {
    if (segments[k] == segments[k - 1]) continue;
    const MapWaypoint& w = map.waypoints[knots.size()];
    CollocationSetup::WaypointKnot knot;
    knot.position = Eigen::Vector2d(w.x, w.y);
    knot.position_tolerance = 0.5 * w.position_tolerance;
    knot.stop = w.stop;
    if (w.theta) {
      const double guess_theta = first.guess.points[2 * k](2);
      knot.fix_theta = true;
      knot.theta = *w.theta + 2 * kPi * std::round((guess_theta - *w.theta) / (2 * kPi));
      knot.theta_tolerance = 0.5 * w.theta_tolerance;
    }
    knots.push_back(knot);
  }
  return knots;
}

// The first round's NLP: uniform mesh (with waypoints: the segment mesh), the options' node
// margins, the goal region's inner half.
CollocationSetup firstSetup(const Map& map, const Trajectory& initial,
                            const RefinementOptions& options, const FirstGuess& first) {
  CollocationSetup setup;
  setup.interval_fractions.assign(options.intervals, 1.0 / options.intervals);
  if (!first.fractions.empty()) {
    setup.interval_fractions = first.fractions;
    setup.interval_segments = first.interval_segments;
    setup.waypoints = waypointKnots(map, first);
  }
  setup.condition = options.condition;
  setup.reaction_margin_extra = options.reaction_margin_extra;
  setup.clearance_margin = options.clearance_margin;
  setup.friction_margin_extra = options.reaction_margin_extra;
  // The replay drifts slightly from the nodes: aim at the inner half of the goal region.
  setup.goal_position_tolerance = 0.5 * map.goal.position_tolerance;
  setup.goal_theta_tolerance = 0.5 * map.goal.theta_tolerance;
  setup.goal_theta = first.goal_course;
  setup.control_rate_weight = options.control_rate_weight;
  setup.tangent_circle_radius = options.tangent_circle_radius;
  setup.min_duration = 1e-3 * std::min(initial.duration(), first.guess.duration);
  setup.max_duration = options.max_duration > 0
                           ? options.max_duration
                           : 10 * std::max(initial.duration(), first.guess.duration);
  return setup;
}

IpoptSettings ipoptSettings(const RefinementOptions& options) {
  IpoptSettings ipopt;
  ipopt.exact_hessian = options.exact_hessian;
  ipopt.finite_difference_jacobian = options.finite_difference_jacobian;
  ipopt.max_iterations = options.max_iterations;
  ipopt.max_cpu_time = options.max_cpu_time;
  ipopt.verbose = options.verbose;
  ipopt.options = options.ipopt_options;
  ipopt.user_scaling = options.user_scaling;
  ipopt.linear_solver = options.linear_solver;
  ipopt.ldlt_static_regularisation = options.ldlt_static_regularisation;
  ipopt.ldlt_skip_doomed_trial = options.ldlt_skip_doomed_trial;
  return ipopt;
}

// One round's solve. A failure with ldlt (not by the time limit or a user stop) is solved again
// with MUMPS, which then does the rest of the refinement (`ipopt` switches): the factorisation
// is ours and young. `ldlt_failure` says what failed.
CollocationSolution solveRound(const Map& map, const CollocationSetup& setup,
                               const CollocationGuess& guess, const RefinementOptions& options,
                               Clock::time_point wall_start, int round, IpoptSettings& ipopt,
                               IpoptSettings round_ipopt, RefinementResult& result,
                               std::string& ldlt_failure) {
  const std::string round_options = round_ipopt.options;
  if (round_ipopt.linear_solver == LinearSolverKind::Ldlt)
    round_ipopt.options = round_options + "\n" + options.ldlt_ipopt_options;
  CollocationSolution solution = solveCollocation(map, setup, guess, round_ipopt);
  if (solution.solved() || round_ipopt.linear_solver != LinearSolverKind::Ldlt ||
      solution.status == SolveStatus::kTimeLimit || solution.status == SolveStatus::kStopped)
    return solution;
  ldlt_failure = solution.ipopt_status;
  if (!solution.linear_solver_error.empty()) ldlt_failure += ": " + solution.linear_solver_error;
  result.mumps_fallback = true;
  result.fallback_reason = "mesh round " + std::to_string(round) + ": " + ldlt_failure;
  result.iterations += solution.iterations;
  ipopt.linear_solver = round_ipopt.linear_solver = LinearSolverKind::Mumps;
  round_ipopt.options = round_options;
  if (options.time_limit > 0)
    round_ipopt.max_cpu_time = std::min(
        round_ipopt.max_cpu_time, std::max(1e-3, options.time_limit - secondsSince(wall_start)));
  return solveCollocation(map, setup, guess, round_ipopt);
}

// Where a solve starts: the coarse start's own solve and a round from the first guess cold, the
// first round after the coarse start from its answer, a mesh round from the last answer.
enum class RoundStart { kCoarseSolve, kCold, kFromCoarse, kWarm };

// Ipopt's settings for one solve: the time left, warm-start options, progress reports. False
// (and result.message set) when the refinement's time limit has run out.
bool roundIpopt(const RefinementOptions& options, Clock::time_point wall_start, int round,
                int intervals, RoundStart start, IpoptSettings& ipopt, RefinementResult& result) {
  if (options.time_limit > 0) {
    const double left = options.time_limit - secondsSince(wall_start);
    if (left <= 0) {
      result.status = RefinementStatus::kTimeLimit;
      result.ipopt_status = "Maximum_CpuTime_Exceeded";
      result.message =
          fmt::format("the refinement time limit ({:.6g} s) ran out before mesh round {}",
                      options.time_limit, round);
      return false;
    }
    ipopt.max_cpu_time = std::min(ipopt.max_cpu_time, left);
  }
  // A mesh round's re-solve starts next to its answer: keep the barrier small so Ipopt does not
  // push the iterate back into the interior and rediscover the active set. After the coarse start
  // the fine mesh moves the switching times, and Ipopt's adaptive barrier took fewer iterations.
  if (start == RoundStart::kWarm || start == RoundStart::kFromCoarse)
    ipopt.options = (start == RoundStart::kWarm ? options.warm_start_ipopt_options
                                                : options.coarse_start_ipopt_options) +
                    "\n" + ipopt.options;
  if (options.progress)
    ipopt.on_iteration = [&options, wall_start, round, intervals,
                          coarse_start = start == RoundStart::kCoarseSolve,
                          last_report = -std::numeric_limits<double>::infinity()](
                             int iteration, double objective, double infeasibility) mutable {
      const double elapsed = secondsSince(wall_start);
      if (elapsed - last_report < options.progress_interval) return;
      last_report = elapsed;
      RefinementProgress progress;
      progress.elapsed = elapsed;
      progress.round = round;
      progress.coarse_start = coarse_start;
      progress.intervals = intervals;
      progress.iterations = iteration;
      progress.objective = objective;
      progress.infeasibility = infeasibility;
      options.progress(progress);
    };
  return true;
}

RefinementRound roundSummary(const CollocationSolution& solution, int intervals,
                             LinearSolverKind linear_solver) {
  RefinementRound summary;
  summary.intervals = intervals;
  summary.linear_solver = linearSolverName(linear_solver);
  summary.factorizations = solution.factorizations;
  summary.skipped_factorizations = solution.skipped_factorizations;
  summary.status = solution.status;
  summary.ipopt_status = solution.ipopt_status;
  summary.iterations = solution.iterations;
  summary.ipopt_time = solution.solve_time;
  summary.ipopt_cpu_time = solution.solve_cpu_time;
  summary.linear_system_time = solution.linear_system_time;
  summary.variables = solution.variables;
  summary.constraints = solution.constraints;
  summary.duration = solution.duration;
  return summary;
}

// The first guess solved on the coarse mesh of options.coarse_intervals and carried to the
// first round's mesh, when that applies and the coarse solve succeeds (else the first guess as it
// is). The coarse solve's figures go to result.coarse_start.
bool coarseStart(const Map& map, const Trajectory& initial, const RefinementOptions& options,
                 const FirstGuess& first, const std::vector<double>& fractions, bool every_obstacle,
                 Clock::time_point wall_start, const IpoptSettings& ipopt, CollocationGuess& guess,
                 RefinementResult& result) {
  const int K = options.coarse_intervals;
  if (K <= 0 || K >= options.intervals || !first.fractions.empty()) return false;
  RefinementOptions coarse_options = options;
  coarse_options.intervals = K;
  const FirstGuess coarse_first = firstGuess(map, initial, coarse_options);
  CollocationSetup setup = firstSetup(map, initial, coarse_options, coarse_first);
  if (!every_obstacle)
    setup.clearance_obstacles = nearbyObstacles(map, coarse_first.guess, options.clearance_window);
  IpoptSettings coarse_ipopt = ipopt;
  if (!roundIpopt(options, wall_start, 0, K, RoundStart::kCoarseSolve, coarse_ipopt, result)) {
    // The first round says so again, with its own message.
    result.status = RefinementStatus::kIpoptFailed;
    result.ipopt_status.clear();
    result.message.clear();
    return false;
  }
  if (coarse_ipopt.linear_solver == LinearSolverKind::Ldlt)
    coarse_ipopt.options += "\n" + options.ldlt_ipopt_options;
  const CollocationSolution solution =
      solveCollocation(map, setup, coarse_first.guess, coarse_ipopt);
  result.coarse_start = roundSummary(solution, K, coarse_ipopt.linear_solver);
  result.iterations += solution.iterations;
  if (!solution.solved()) return false;
  CollocationGuess coarse;
  coarse.points = solution.points;
  coarse.duration = solution.duration;
  if (options.warm_start_multipliers) coarse.duals = solution.duals;
  guess = resampleSolution(*map.vehicle, coarse, setup.interval_fractions, fractions);
  return true;
}

// With nodes_from_route, the options grown with the first guess's route: K, the coarse K (in
// proportion, so the coarse mesh resolves the route as a short route's does) and the per-solve
// time limit (an iteration costs about K times as much).
RefinementOptions scaledToRoute(const Map& map, const Trajectory& initial,
                                const RefinementOptions& options) {
  if (!options.nodes_from_route) return options;
  const double scale = nodeScale(firstGuessRouteShape(map, initial, options));
  RefinementOptions scaled = options;
  scaled.intervals = scaledIntervals(options.intervals, scale);
  scaled.coarse_intervals = scaledIntervals(options.coarse_intervals, scale);
  scaled.max_cpu_time = options.max_cpu_time * scale;
  // More corners, more places a round's verification finds a few mm between knots: two more
  // rounds per unit of scale (none for a short route).
  scaled.max_mesh_rounds =
      options.max_mesh_rounds + 2 * static_cast<int>(std::ceil(scale - 1 - 1e-12));
  return scaled;
}

// The refined trajectory as written: every knot and midpoint, voltages linear between them.
Trajectory candidateTrajectory(const Map& map, const Trajectory& initial,
                               const std::vector<double>& fractions,
                               const std::vector<int>& interval_segments,
                               const CollocationSolution& solution) {
  const Vehicle& vehicle = *map.vehicle;
  const double U_max = map.limits.voltage;
  Trajectory out = trajectoryHeader(map, "refined", ControlInterpolation::Linear);
  if (!initial.map.empty()) out.map = initial.map;
  out.planner = initial.planner.empty() ? "hermite-simpson" : initial.planner + "+hermite-simpson";
  out.seed = initial.seed;
  const std::vector<double> s = pointTimes(fractions);
  const double t0 = initial.t.empty() ? 0.0 : initial.t.front();
  for (std::size_t p = 0; p < s.size(); ++p) {
    const CollocationPoint& z = solution.points[p];
    // Ipopt may relax bounds by ~1e-8 relative: the written voltages respect U_max exactly.
    const Vec3 U = Vec3(z.tail<3>()).cwiseMax(-U_max).cwiseMin(U_max);
    out.t.push_back(t0 + s[p] * solution.duration);
    out.states.push_back(z.head<6>());
    out.controls.push_back(U);
    out.reactions.push_back(reactions(vehicle, Vec3(z.segment<3>(3)), U));
  }
  for (std::size_t k = 1; k < interval_segments.size(); ++k)  // the waypoint knots
    if (interval_segments[k] != interval_segments[k - 1])
      out.waypoint_times.push_back(out.t[2 * k]);
  return out;
}

double activeFraction(const Trajectory& trajectory, double margin) {
  if (trajectory.reactions.empty()) return 0;
  std::size_t active = 0;
  for (const Vec3& N : trajectory.reactions)
    if (N.minCoeff() - margin < 0.05) ++active;
  return double(active) / double(trajectory.reactions.size());
}

const char* conditionName(ReactionConstraintKind kind) {
  return kind == ReactionConstraintKind::Exact ? "exact" : "ball";
}

// The refinement's status after a solve that ended so, until a round's trajectory verifies.
RefinementStatus refinementStatusAfter(SolveStatus solve) {
  switch (solve) {
    case SolveStatus::kConverged:
      return RefinementStatus::kNotVerified;
    case SolveStatus::kTimeLimit:
      return RefinementStatus::kTimeLimit;
    case SolveStatus::kIterationLimit:
      return RefinementStatus::kIterationLimit;
    default:
      return RefinementStatus::kIpoptFailed;
  }
}

// The refined trajectory's verification record on success, the reason otherwise.
void concludeRefinement(const Trajectory& initial, const RefinementOptions& options, int intervals,
                        RefinementResult& result) {
  if (result.success()) {
    Trajectory& out = result.trajectory;
    out.planning_time = initial.planning_time + result.solve_time;
    out.verification = result.verification.toJson();
    out.verification["refinement"] = {
        {"condition", conditionName(options.condition)},
        {"ipopt_status", result.ipopt_status},
        {"ipopt_iterations", result.iterations},
        {"mesh_rounds", result.mesh_rounds},
        {"intervals", intervals},
        {"active_fraction", result.active_fraction},
        {"refine_time", result.solve_time},
        {"initial_duration", initial.duration()},
        {"linear_solver", result.linear_solver},
        {"mumps_fallback", result.mumps_fallback},
    };
    if (result.mumps_fallback)
      out.verification["refinement"]["fallback_reason"] = result.fallback_reason;
    // The coarse solve the first round started from (null: from the first guess).
    out.verification["refinement"]["coarse_start"] =
        result.coarse_start ? nlohmann::json{{"intervals", result.coarse_start->intervals},
                                             {"ipopt_status", result.coarse_start->ipopt_status},
                                             {"ipopt_iterations", result.coarse_start->iterations}}
                            : nlohmann::json(nullptr);
    if (result.robust) out.verification["refinement"]["robust_vertices"] = result.robust->toJson();
  } else if (!result.message.empty()) {
    // the time limit: said above
  } else if (result.status == RefinementStatus::kNotVerified) {
    result.message = "the refined trajectory failed verification after " +
                     std::to_string(result.mesh_rounds) + " mesh refinement rounds";
  } else {
    result.message = "Ipopt failed: " + result.ipopt_status;
  }
  if (!result.success() && result.mumps_fallback)
    result.message +=
        " (after an ldlt failure, " + result.fallback_reason + ", retried with MUMPS)";
}

}  // namespace

const char* solveStatusName(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged:
      return "converged";
    case SolveStatus::kTimeLimit:
      return "time limit";
    case SolveStatus::kIterationLimit:
      return "iteration limit";
    case SolveStatus::kStopped:
      return "stopped";
    case SolveStatus::kFailed:
      break;
  }
  return "failed";
}

const char* refinementStatusName(RefinementStatus status) {
  switch (status) {
    case RefinementStatus::kVerified:
      return "verified";
    case RefinementStatus::kNotVerified:
      return "not verified";
    case RefinementStatus::kTimeLimit:
      return "time limit";
    case RefinementStatus::kIterationLimit:
      return "iteration limit";
    case RefinementStatus::kIpoptFailed:
      break;
  }
  return "Ipopt failed";
}

const char* linearSolverName(LinearSolverKind kind) {
  return kind == LinearSolverKind::Ldlt ? "ldlt" : "mumps";
}

LinearSolverKind parseLinearSolver(const std::string& name, const std::string& field) {
  if (name == "ldlt") return LinearSolverKind::Ldlt;
  if (name == "mumps") return LinearSolverKind::Mumps;
  throw InputError(field, "must be ldlt or mumps, not \"" + name + "\"");
}

InitialGuessKind parseInitialGuess(const std::string& name, const std::string& field) {
  if (name == "shortcut") return InitialGuessKind::Shortcut;
  if (name == "route") return InitialGuessKind::Retimed;
  if (name == "resampled") return InitialGuessKind::Resampled;
  throw InputError(field, "must be shortcut, route or resampled, not \"" + name + "\"");
}

RefinementResult refineTrajectory(const Map& map, const Trajectory& initial,
                                  const RefinementOptions& requested) {
  checkRefinementInput(map, initial, requested);
  const auto wall_start = Clock::now();
  const double cpu_start = threadCpuSeconds();
  const RefinementOptions options = scaledToRoute(map, initial, requested);
  const FirstGuess first = firstGuess(map, initial, options);
  CollocationSetup setup = firstSetup(map, initial, options, first);
  IpoptSettings ipopt = ipoptSettings(options);  // MUMPS after an ldlt failure (solveRound)
  const std::vector<double> first_fractions = setup.interval_fractions;
  const std::vector<int> first_segments = setup.interval_segments;
  std::vector<double> fractions = first_fractions;
  CollocationGuess guess = first.guess;
  bool every_obstacle = !(options.clearance_window > 0);
  RefinementResult result;
  // From the first guess (else from the coarse start's or the previous round's answer).
  RoundStart start = coarseStart(map, initial, options, first, fractions, every_obstacle,
                                 wall_start, ipopt, guess, result)
                         ? RoundStart::kFromCoarse
                         : RoundStart::kCold;
  for (int round = 0;; ++round) {
    setup.interval_fractions = fractions;
    setup.clearance_obstacles.clear();
    if (!every_obstacle)
      setup.clearance_obstacles = nearbyObstacles(map, guess, options.clearance_window);
    guess.duration = std::min(std::max(guess.duration, setup.min_duration), setup.max_duration);
    IpoptSettings round_ipopt = ipopt;
    const int intervals = static_cast<int>(fractions.size());
    if (!roundIpopt(options, wall_start, round, intervals, start, round_ipopt, result)) break;
    start = RoundStart::kWarm;
    std::string ldlt_failure;
    const CollocationSolution solution = solveRound(map, setup, guess, options, wall_start, round,
                                                    ipopt, round_ipopt, result, ldlt_failure);
    result.status = refinementStatusAfter(solution.status);
    result.ipopt_status = solution.ipopt_status;
    result.linear_solver = linearSolverName(ipopt.linear_solver);
    result.iterations += solution.iterations;
    result.mesh_rounds = round;
    RefinementRound summary = roundSummary(solution, intervals, ipopt.linear_solver);
    summary.ldlt_failure = ldlt_failure;
    if (!solution.solved()) {
      result.rounds.push_back(summary);
      break;
    }
    fractions = solution.interval_fractions;  // with waypoints, the segments' durations moved
    setup.interval_fractions = fractions;
    Trajectory candidate =
        candidateTrajectory(map, initial, fractions, setup.interval_segments, solution);
    result.verification = verifyTrajectory(map, candidate, options.verification);
    result.active_fraction = activeFraction(candidate, map.limits.reaction_margin);
    summary.verified = result.verification.passed;
    if (!result.verification.violations.empty()) {
      summary.worst_violation = violationName(result.verification.violations.front().what);
      summary.worst_amount = result.verification.violations.front().amount;
    }
    result.rounds.push_back(summary);
    if (result.verification.passed) {
      result.status = RefinementStatus::kVerified;
      if (!map.uncertainty.empty()) result.robust = checkRobustVertices(map, candidate);
      result.trajectory = std::move(candidate);
      break;
    }
    if (round >= options.max_mesh_rounds) break;

    const MeshDecision next = decideNextMesh(
        map, {setup, result.verification, candidate, solution.duration,
              intervalReplayErrors(*map.vehicle, solution.points, fractions, solution.duration)});
    setup.reaction_margin_extra = next.reaction_margin_extra;
    setup.friction_margin_extra = next.friction_margin_extra;
    setup.clearance_margin = next.clearance_margin;
    if (next.restart_with_every_obstacle) {
      every_obstacle = true;
      guess = first.guess;
      fractions = first_fractions;
      setup.interval_segments = first_segments;
      start = RoundStart::kCold;
      continue;
    }
    guess.points = solution.points;
    guess.duration = solution.duration;
    if (options.warm_start_multipliers) guess.duals = solution.duals;
    bisect(*map.vehicle, next.bisect, fractions, guess, solution.duration);
    if (!setup.interval_segments.empty()) bisectSegments(next.bisect, setup.interval_segments);
  }
  result.solve_time = secondsSince(wall_start);
  result.cpu_time = threadCpuSeconds() - cpu_start;
  concludeRefinement(initial, options, static_cast<int>(fractions.size()), result);
  return result;
}

}  // namespace omniplan
