// omniplan plan [MAP.json]: kinodynamic planning (OMPL), refinement (collocation), built-in dense
// verification, the trajectory file and the SVG report. Without a map it plans on the slalom map.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "omniplan/collocation/collocation.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/kinodynamic/kinodynamic.hpp"
#include "omniplan/report/report.hpp"

namespace omniplan::cli {
namespace {

struct PlanOptions {
  std::string map = "slalom";
  std::string planner = "SST";
  double time_limit = 30;
  unsigned long seed = 1;
  unsigned long max_iterations = 0;
  std::string out = "out/trajectory.json";
  std::string report = "out/report.svg";
  bool no_refine = false;
  int nodes = 100;
  double refine_time_limit = 120;
  std::string condition = "exact";
  InitialGuessKind initial_guess = InitialGuessKind::Shortcut;
  bool json = false;
  bool quiet = false;
};

std::string seconds(double t, int digits = 2) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, t);
  return buffer;
}

ReactionConstraintKind parseCondition(const std::string& name) {
  if (name == "exact") return ReactionConstraintKind::Exact;
  if (name == "ball") return ReactionConstraintKind::Ball;
  throw InputError("--condition",
                   "must be 'exact' (Theorem 1) or 'ball' (Theorem 2), not '" + name + "'");
}

void validate(const PlanOptions& o) {
  if (!(std::isfinite(o.time_limit) && o.time_limit > 0))
    throw InputError("--time-limit", "must be a positive number of seconds");
  if (o.nodes < 2) throw InputError("--nodes", "must be at least 2");
  if (!(std::isfinite(o.refine_time_limit) && o.refine_time_limit > 0))
    throw InputError("--refine-time-limit", "must be a positive number of seconds");
  parseCondition(o.condition);
  canonicalPlannerName(o.planner);
}

void printVerification(const char* what, const VerificationReport& v) {
  const std::string text = v.summaryText();
  std::cout << what << ": " << text;
  if (text.empty() || text.back() != '\n') std::cout << "\n";
}

// The `plan --json` summary; `omniplan bench` reads "planner" and "refinement" from it.
nlohmann::json summaryJson(const PlanOptions& o, const Map& map, const KinodynamicResult& planned,
                           const VerificationReport* kino_check, const RefinementResult* refined) {
  nlohmann::json planner = {{"name", planned.planner},
                            {"solved", planned.solved},
                            {"approximate", planned.approximate},
                            {"planning_time", planned.planning_time},
                            {"iterations", planned.iterations},
                            {"stopped_by_time_limit", planned.stopped_by_time_limit}};
  if (planned.solved) {
    planner["first_solution_time"] = planned.first_solution_time;
    planner["duration"] = planned.trajectory.duration();
    planner["path_length"] = planned.path_length;
    planner["segments"] = planned.segments;
  }
  if (kino_check) {
    planner["min_reaction_margin"] = kino_check->min_reaction_margin;
    planner["verification"] = kino_check->toJson();
  }
  nlohmann::json refinement = {{"ran", refined != nullptr}};
  if (refined) {
    refinement["success"] = refined->success;
    refinement["ipopt_status"] = refined->ipopt_status;
    refinement["message"] = refined->message;
    refinement["solve_time"] = refined->solve_time;
    refinement["iterations"] = refined->iterations;
    refinement["mesh_rounds"] = refined->mesh_rounds;
    refinement["condition"] = o.condition;
    refinement["verification_passed"] = refined->verification.passed;
    if (refined->success) {
      refinement["duration"] = refined->trajectory.duration();
      refinement["min_reaction_margin"] = refined->verification.min_reaction_margin;
      refinement["active_fraction"] = refined->active_fraction;
    }
  }
  return {{"map", map.name},    {"map_file", map.source},
          {"seed", o.seed},     {"time_limit", o.time_limit},
          {"planner", planner}, {"refinement", refinement}};
}

int runPlan(const PlanOptions& o) {
  validate(o);
  const Map map = loadMap(resolveMapFile(o.map));

  KinodynamicOptions options;
  options.planner = o.planner;
  options.time_limit = o.time_limit;
  options.seed = o.seed;
  options.max_iterations = o.max_iterations;
  if (!o.quiet)
    options.progress = [](const KinodynamicProgress& p) {
      std::cerr << "plan: " << seconds(p.elapsed, 1) << " s, " << p.iterations << " iterations, "
                << (p.solved ? "best duration " + seconds(p.best_duration) + " s"
                             : std::string("no solution yet"))
                << "\n";
    };
  const KinodynamicResult planned = planKinodynamic(map, options);
  if (!planned.solved) {
    const GoalError& e = planned.goal_error;
    std::cerr << "omniplan plan: no solution within " << o.time_limit << " s (" << planned.planner
              << ", seed " << o.seed << ", " << planned.iterations << " iterations";
    if (planned.approximate)
      std::cerr << "; closest approach " << seconds(e.position, 3) << " m, " << seconds(e.theta, 3)
                << " rad, " << seconds(e.speed, 3) << " m/s from the goal";
    std::cerr << ")\n";
    if (o.json) std::cout << summaryJson(o, map, planned, nullptr, nullptr).dump(2) << "\n";
    return kNoSolution;
  }

  // Built-in verification of the planner's own trajectory: dense adaptive replay.
  Trajectory kinodynamic = planned.trajectory;
  const VerificationReport kino_check = verifyTrajectory(map, kinodynamic);
  kinodynamic.verification = kino_check.toJson();

  Trajectory final_trajectory = kinodynamic;
  VerificationReport final_check = kino_check;
  std::optional<RefinementResult> refined;
  std::string refine_note;
  if (kino_check.passed && !o.no_refine) {
    RefinementOptions ropts;
    ropts.intervals = o.nodes;
    ropts.condition = parseCondition(o.condition);
    ropts.time_limit = o.refine_time_limit;
    ropts.initial_guess = o.initial_guess;
    if (!o.quiet)
      std::cerr << "plan: refining by collocation (K = " << o.nodes << ", " << o.condition
                << " reaction condition)\n";
    if (!o.quiet)
      ropts.progress = [](const RefinementProgress& p) {
        char line[160];
        std::snprintf(line, sizeof line,
                      "plan: refining, %.1f s, mesh round %d (K = %d): %d Ipopt iterations, T %.3f "
                      "s, infeasibility %.1e\n",
                      p.elapsed, p.round, p.intervals, p.iterations, p.objective, p.infeasibility);
        std::cerr << line;
      };
    refined = refineTrajectory(map, kinodynamic, ropts);
    if (refined->success) {
      final_trajectory = refined->trajectory;
      final_check = refined->verification;
      // verification: the figures and, under "refinement", the rounds (set by refineTrajectory)
      final_trajectory.planner = kinodynamic.planner;
      final_trajectory.seed = kinodynamic.seed;
      final_trajectory.planning_time = kinodynamic.planning_time;
    } else {
      refine_note = "refinement failed (" + refined->ipopt_status +
                    (refined->message.empty() ? "" : ": " + refined->message) +
                    "); keeping the kinodynamic trajectory";
    }
  }

  if (!refine_note.empty()) std::cerr << "omniplan plan: warning: " << refine_note << "\n";
  if (final_check.passed) writeTrajectoryFile(o.out, final_trajectory);
  if (!o.report.empty()) writeReport(o.report, map, final_trajectory, final_check);

  if (o.json) {
    nlohmann::json j = summaryJson(o, map, planned, &kino_check, refined ? &*refined : nullptr);
    j["stage"] = final_trajectory.stage;
    j["duration"] = final_trajectory.duration();
    j["verification"] = final_check.toJson();
    j["out"] = final_check.passed ? nlohmann::json(o.out) : nlohmann::json();
    j["report"] = o.report.empty() ? nlohmann::json() : nlohmann::json(o.report);
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "map " << map.name << " (" << map.source << ")\n"
              << "planner " << planned.planner << ", seed " << o.seed << ": first solution after "
              << seconds(planned.first_solution_time) << " s, search ended after "
              << seconds(planned.planning_time) << " s, " << planned.iterations << " iterations"
              << (planned.stopped_by_time_limit ? " (time limit: not reproducible)" : "") << "\n"
              << "kinodynamic trajectory: " << seconds(kinodynamic.duration()) << " s, "
              << kinodynamic.t.size() << " knots (zero-order hold)\n";
    printVerification("verification (kinodynamic)", kino_check);
    if (refined && refined->success) {
      std::cout << "refined trajectory: " << seconds(final_trajectory.duration()) << " s, "
                << final_trajectory.t.size() << " knots (" << refined->iterations
                << " Ipopt iterations, " << refined->rounds.size() << " mesh round"
                << (refined->rounds.size() == 1 ? "" : "s") << ", " << seconds(refined->solve_time)
                << " s), "
                << seconds(100 * (1 - final_trajectory.duration() / kinodynamic.duration()), 0)
                << " % shorter; reaction constraint active (N_i - eps < 0.05 N) at "
                << seconds(100 * refined->active_fraction, 0) << " % of the knots\n";
      printVerification("verification (refined)", final_check);
    }
    if (final_check.passed) std::cout << "trajectory: " << o.out << "\n";
    if (!o.report.empty()) std::cout << "report: " << o.report << "\n";
  }
  if (!final_check.passed) {
    std::cerr << "omniplan plan: the trajectory failed verification\n";
    return kVerificationFailed;
  }
  return kOk;
}

}  // namespace

void addPlanCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<PlanOptions>();
  CLI::App* sub = app.add_subcommand(
      "plan", "Plan a time-optimal, no-overturn trajectory on a map (default: the slalom map)");
  sub->add_option("MAP", opts->map, "map file, or the name of a shipped map (default slalom)");
  sub->add_option("--planner", opts->planner, "SST (default), RRT, KPIECE1, EST or PDST");
  sub->add_option("--time-limit", opts->time_limit, "wall-clock limit of the search [s] (30)");
  sub->add_option("--seed", opts->seed, "random seed; same seed, same result (1)");
  sub->add_option("--max-iterations", opts->max_iterations,
                  "deterministic cap on planner iterations (0: none)");
  sub->add_option("--out", opts->out, "trajectory file (default out/trajectory.json)");
  sub->add_option("--report", opts->report, "SVG report (default out/report.svg; '' for none)");
  sub->add_flag("--no-refine", opts->no_refine, "skip the collocation refinement");
  sub->add_option("--nodes", opts->nodes, "collocation intervals K (100)");
  sub->add_option("--refine-time-limit", opts->refine_time_limit,
                  "wall-clock limit of the refinement, every mesh round [s] (120)");
  sub->add_option("--condition", opts->condition,
                  "reaction constraint in the refinement: exact (Theorem 1) or ball (Theorem 2)");
  sub->add_option("--initial-guess", opts->initial_guess,
                  "refinement's first guess: shortcut (the route shortcut and smoothed, default), "
                  "route (as it is) or resampled (OMPL's timing)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, InitialGuessKind>{{"shortcut", InitialGuessKind::Shortcut},
                                                  {"route", InitialGuessKind::Retimed},
                                                  {"resampled", InitialGuessKind::Resampled}}));
  sub->add_flag("--json", opts->json, "print one JSON summary object");
  sub->add_flag("--quiet", opts->quiet, "no progress lines on stderr");
  sub->callback([opts, &run] { run = [opts] { return runPlan(*opts); }; });
}

}  // namespace omniplan::cli
