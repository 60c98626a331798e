// omniplan plan [MAP.json]: the whole planning job (planTrajectory, docs/planning.md §1); here
// only its options and what it prints. Without a map it plans on the slalom map.
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/map_overrides.hpp"
#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/parameter_uncertainty.hpp"
#include "omniplan/kinodynamic/ompl_messages.hpp"
#include "omniplan/planner/homotopy.hpp"
#include "omniplan/planner/plan_summary.hpp"

namespace omniplan::cli {
namespace {

struct PlanArguments {
  std::string map = "slalom", condition = "exact", linear_solver = "ldlt", guess = "shortcut";
  std::string feedback_weights;  // a JSON object as the file's feedback.weights; "": defaults
  std::string uncertainty;       // a JSON object as the map's "uncertainty" block; "": the map's
  PlanOptions plan;
  PlanOutputs outputs{"out/trajectory.json", "out/report.svg"};
  MapOverrideArguments map_overrides;  // --start, --goal, --vehicle, --voltage, --margin
  bool no_refine = false, json = false, quiet = false;
};

void printVerification(const char* what, const std::string& text) {
  std::cout << what << ": " << text << (text.empty() || text.back() != '\n' ? "\n" : "");
}

// One line per route candidate (only when there were several).
void printCandidates(const PlanResult& r) {
  if (r.candidates.size() < 2) return;
  std::cout << "routes: " << r.candidates.size() << " candidates (seed, homotopy signature, "
            << "search time, kinodynamic and refined duration)\n";
  for (const RouteCandidate& c : r.candidates) {
    const bool solved = c.search.status == KinodynamicStatus::kSolved;
    std::cout << (c.chosen ? "  * " : "    ") << c.index << ": ";
    if (c.geometric)
      std::cout << c.route.planner << " route (not OMPL), [" << shortSignature(c.signature) << "]";
    else
      std::cout << "seed " << c.seed << ", [" << shortSignature(c.signature) << "], "
                << fixed(c.search.planning_time, 2) << " s";
    if (solved) std::cout << ", " << fixed(c.search.trajectory.duration(), 3) << " s";
    if (c.refined()) {
      std::cout << " -> refined " << fixed(c.refinement->trajectory.duration(), 3) << " s in "
                << fixed(c.refinement->solve_time, 2) << " s, verified";
      const std::string rejection = robustRejection(c);  // under an uncertainty block
      if (!rejection.empty()) std::cout << "; not kept: " << rejection;
    } else if (c.refinement)
      std::cout << " -> refinement failed (" << c.refinement->ipopt_status << ")";
    else if (!c.skipped.empty())
      std::cout << " (" << c.skipped << ")";
    std::cout << (c.chosen ? "  <- chosen" : "") << "\n";
  }
}

void printResult(const PlanResult& r, const PlanOutputs& outputs, bool written) {
  printCandidates(r);
  const KinodynamicResult& s = r.search;
  std::cout << "map " << r.map_name << " (" << r.map_file << ")\n";
  if (s.status == KinodynamicStatus::kSolved) {
    std::cout << "planner " << s.planner << ", seed " << s.trajectory.seed
              << ": first solution after " << fixed(s.first_solution_time)
              << " s, search ended after " << fixed(s.planning_time) << " s, " << s.iterations
              << " iterations" << (s.stopped_by_time_limit ? " (time limit: not reproducible)" : "")
              << "\nkinodynamic trajectory: " << fixed(s.trajectory.duration()) << " s, "
              << s.trajectory.t.size() << " knots (zero-order hold)\n";
    printVerification("verification (kinodynamic)", r.search_verification->summaryText());
  } else {  // a geometric route's refinement (docs/planning.md §1.3)
    const std::string method =
        r.chosen >= 0 ? r.candidates[static_cast<std::size_t>(r.chosen)].route.planner : "";
    std::cout << "planner " << s.planner << ": no OMPL search succeeded (" << s.iterations
              << " iterations in " << fixed(s.planning_time) << " s); the route is a " << method
              << " route, not OMPL's\n";
  }
  if (r.refinement && r.refinement->success()) {
    const RefinementResult& f = *r.refinement;
    std::cout << "refined trajectory: " << fixed(r.trajectory.duration()) << " s, "
              << r.trajectory.t.size() << " knots (" << f.iterations << " Ipopt iterations, "
              << f.rounds.size() << " mesh round" << (f.rounds.size() == 1 ? "" : "s") << ", "
              << fixed(f.solve_time) << " s), "
              << (s.status == KinodynamicStatus::kSolved
                      ? fixed(100 * (1 - r.trajectory.duration() / s.trajectory.duration()), 0) +
                            " % shorter; "
                      : std::string())
              << "reaction constraint active (N_i - eps < 0.05 N) at "
              << fixed(100 * f.active_fraction, 0) << " % of the knots\n";
    printVerification("verification (refined)", r.verification.summaryText());
    if (f.robust)
      std::cout << fmt::format(
          "robust check (open loop, {} corner vehicles of the uncertainty box): min N_i - eps = "
          "{:.4f} N, max |U_i| = {:.3f} V of {:.3f} V{}: {}\n",
          f.robust->vehicles, f.robust->min_reaction_margin, f.robust->max_voltage,
          f.robust->voltage_allowance,
          f.robust->min_friction_margin
              ? fmt::format(", min mu N_i - |F_i| = {:.4f} N", *f.robust->min_friction_margin)
              : "",
          f.robust->passed() ? "passed" : "FAILED");
  }
  if (r.closed_loop) {
    std::cout << r.closed_loop->summaryText();  // docs/feedback.md §5
    std::cout << retighteningText(r.candidates[static_cast<std::size_t>(r.chosen)].retightening);
  }
  for (const auto& [label, file] :
       {std::pair{"trajectory", outputs.trajectory_file}, std::pair{"report", outputs.report_file}})
    if (written && !file.empty()) std::cout << label << ": " << file << "\n";
}

int runPlan(PlanArguments& a) {
  PlanOptions& o = a.plan;
  o.refine = !a.no_refine;
  o.condition = reactionConstraintFromName(a.condition);
  o.linear_solver = parseLinearSolver(a.linear_solver, "--linear-solver");
  o.initial_guess = parseInitialGuess(a.guess, "--initial-guess");
  if (!a.uncertainty.empty())
    o.uncertainty = parseUncertainty(
        json_fields::parseText(a.uncertainty, "--uncertainty", "--uncertainty"), "--uncertainty");
  if (!a.feedback_weights.empty())
    o.feedback_weights = trackingWeightsFromJson(
        json_fields::parseText(a.feedback_weights, "--feedback-weights", "--feedback-weights"),
        "--feedback-weights");
  validate(o);
  checkPlanOutputs(a.outputs);  // before the search: a refused path costs no planning
  const Map map = loadMapWith(a.map, a.map_overrides);
  if (!a.quiet) {
    o.search_progress = [](const KinodynamicProgress& p) {
      std::cerr << "plan: " << fixed(p.elapsed, 1) << " s, " << p.iterations << " iterations, "
                << (p.solved ? "best duration " + fixed(p.best_duration) + " s" : "no solution yet")
                << "\n";
    };
    o.refinement_started = [&a] {
      std::cerr << "plan: refining by collocation ("
                << (a.plan.nodes_from_route ? "K from the route, at least " : "K = ")
                << a.plan.intervals << ", " << a.condition << " reaction condition)\n";
    };
    o.refinement_progress = [](const RefinementProgress& p) {
      std::cerr << fmt::format(
          "plan: refining, {:.1f} s, {} (K = {}): {} Ipopt iterations, T {:.3f} s, "
          "infeasibility {:.1e}\n",
          p.elapsed, p.coarse_start ? "coarse start" : "mesh round " + std::to_string(p.round),
          p.intervals, p.iterations, p.objective, p.infeasibility);
    };
  }
  const OmplMessages ompl_messages(std::cerr, a.quiet, "plan");
  const PlanResult r = planTrajectory(map, o);
  if (!r.warning.empty()) std::cerr << "omniplan plan: warning: " << r.warning << "\n";
  const bool written = writePlanOutputs(map, r, a.outputs);  // nothing unless verified
  if (a.json) std::cout << toJson(r, o, a.outputs).dump(2) << "\n";
  if (!a.json && r.status != PlanStatus::kNoSolution) printResult(r, a.outputs, written);
  if (r.status == PlanStatus::kVerified) return kOk;
  std::cerr << "omniplan plan: " << r.message << "\n";
  return r.status == PlanStatus::kNoSolution ? kNoSolution : kVerificationFailed;
}

}  // namespace

void addPlanCommand(CLI::App& app, Runner& run) {
  auto a = std::make_shared<PlanArguments>();
  PlanOptions& o = a->plan;
  CLI::App* sub = app.add_subcommand(
      "plan", "Plan a time-optimal, no-overturn trajectory on a map (default: the slalom map)");
  sub->add_option("MAP", a->map,
                  "map file (JSON, or a map_server YAML occupancy grid), or the name of a shipped "
                  "map (default slalom)");
  addMapOverrideOptions(sub, a->map_overrides);
  sub->add_option("--planner", o.planner, "SST (default), RRT, KPIECE1, EST or PDST");
  sub->add_option("--time-limit", o.time_limit,
                  "wall-clock limit of the searches, all routes together [s] (30)");
  sub->add_option("--seed", o.seed, "random seed; same seed, same result (1)")
      ->check(wholeNumber(0, UINT64_MAX));
  sub->add_option("--max-iterations", o.max_iterations,
                  "deterministic cap on planner iterations, per search (0: none)")
      ->check(wholeNumber(0, UINT64_MAX));
  sub->add_option("--improvement-iterations", o.improvement_iterations,
                  "SST iterations after its first solution, per search (0: stop at the first, "
                  "default; -1: max(20000, iterations to the first solution))")
      ->check(CLI::Range(-1L, 1'000'000'000L));
  sub->add_option("--routes", o.routes,
                  "candidate routes: searches with seeds seed, seed+1, ...; the fastest verified "
                  "refinement is kept (4; 1: one search)");
  sub->add_option("--geometric-routes", o.geometric_routes,
                  "candidates from a visibility graph, not OMPL: the shortest route of up to N "
                  "homotopy classes, refined beside the searches' (3; 0: none)")
      ->check(CLI::Range(0, 1000));
  sub->add_option("--geometric-searches", o.searches_with_geometric,
                  "searches (seeds seed, seed+1, ...) when there are geometric candidates, "
                  "instead of --routes (1)")
      ->check(CLI::Range(1, 1000));
  sub->add_option("--geometric-search-iterations", o.geometric_search_iterations,
                  "iteration cap of those searches; run again without it when no geometric "
                  "refinement is kept (20000; 0: none)")
      ->check(wholeNumber(0, UINT64_MAX));
  sub->add_option("--screen-nodes", o.screen_intervals,
                  "with two or more geometric candidates: K of the coarse solve that picks which "
                  "to refine (30; 0: refine every candidate)");
  sub->add_option("--screen-margin", o.screen_margin,
                  "refine the candidates whose coarse T is within (1 + this) x the least (0.03)");
  sub->add_option("--jobs", o.jobs,
                  "threads of the searches and refinements (0: one per core, default; 1: serial)");
  sub->add_option("--out", a->outputs.trajectory_file, "trajectory file (out/trajectory.json)");
  sub->add_option("--report", a->outputs.report_file, "SVG report (out/report.svg; '': none)");
  sub->add_flag("--no-refine", a->no_refine, "skip the collocation refinement");
  sub->add_option("--nodes", o.intervals,
                  "collocation intervals K, the same for every route (default: from the route's "
                  "length and turning, 100 for a short one)")
      ->check(wholeNumber(2, 10'000));
  sub->add_option("--coarse-nodes", o.coarse_intervals,
                  "K of the coarse solve the refinement starts from (30; 0: from the first "
                  "guess directly)")
      ->check(wholeNumber(0, 10'000));
  sub->add_option("--refine-time-limit", o.refine_time_limit,
                  "wall-clock limit of the refinements, every route and mesh round [s] (120)");
  sub->add_option("--condition", a->condition,
                  "reaction constraint in the refinement: exact (Theorem 1) or ball (Theorem 2)");
  sub->add_option("--linear-solver", a->linear_solver,
                  "factorisation of the refinement's KKT systems: ldlt (ours, default) or mumps");
  sub->add_option(
      "--initial-guess", a->guess,
      "refinement's first guess: shortcut (the route shortcut, default), route, resampled");
  sub->add_option("--uncertainty", a->uncertainty,
                  "parameter tolerances as a JSON object, replacing the map's \"uncertainty\" "
                  "block, e.g. '{\"mass\": 0.1, \"com_offset\": 0.01}' (docs/robust.md)");
  addFeedbackWeightsOption(sub, a->feedback_weights, "");
  sub->add_option("--closed-loop-rounds", o.closed_loop_rounds,
                  "with an uncertainty block: re-refinements with raised margins when the "
                  "closed-loop check fails (3; 0: none; docs/feedback.md §6)")
      ->check(CLI::Range(0, 20));
  sub->add_option("--closed-loop-samples", o.closed_loop_samples,
                  "with an uncertainty block: random vehicles of the closed-loop robust check "
                  "besides the nominal one and the box's vertices, seeded with --seed (100)");
  sub->add_option("--deviation-tolerance", o.verification.state_deviation_tolerance,
                  "verification: largest replay-vs-stored state difference at the knots (0.05)");
  sub->add_flag("--json", a->json, "print one JSON summary object");
  sub->add_flag("--quiet", a->quiet, "no progress lines or OMPL messages on stderr");
  sub->callback([a, &run, sub] {
    a->plan.nodes_from_route = sub->count("--nodes") == 0;  // --nodes fixes K
    run = [a] { return runPlan(*a); };
  });
}

}  // namespace omniplan::cli
