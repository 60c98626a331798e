// Collocation refinement benchmark (not a test). Per map: the OMPL trajectory (SST, seeds 1..N),
// then the refinement from it, reporting
//   - solve time of the first Ipopt solve and of the whole refinement (mesh rounds included) for
//     K = 50, 100, 200 (how the cost grows with K);
//   - the same K = 100 problem with Ipopt's finite-difference Jacobian, as a ratio in this run;
//   - the refined duration against the OMPL one, its spread over the seeds, the share of nodes
//     where the reaction constraint is active (N_i − ε < 0.05 N), and the Theorem 2 ball's time;
//   - where the K = 100 first solve's time goes: NLP size, iterations, ms per iteration and the
//     share in Ipopt's linear-system solves, also for the FD solve.
// Linear solver: ldlt (the default) or MUMPS (--linear-solver mumps); bench_kkt compares them.
//
//   bench_collocation [--maps slalom,pillar,...] [--seeds N] [--intervals 50,100,200]
//                     [--no-fd] [--no-ball] [--time-limit S] [--verbose] [--ipopt 'name value']
//                     [--linear-solver ldlt|mumps] [--resampled | --route] [--compare-guesses]
//                     [--done-when [--quick] [--fd-seeds N] [--plan-seeds N]
//                      [--plan-routes 4,1]]
//
// --compare-guesses: only K = 100, from the retimed route and from its shortcut (the default),
// seeds outermost; after each seed the table so far (first-solve iterations, refined durations).
//
// --done-when [--seeds 10] [--fd-seeds 3] [--fd-max-cpu 60] [--plan-seeds 5] [--plan-routes 4,1]
// [--no-mumps] [--warm-start-ipopt 'name value\n...'] [--coarse-nodes K]
// [--no-warm-multipliers]: issue 13's
// figures in one run (bench_collocation_done_when.hpp): ldlt against MUMPS, the skip, the start
// guesses, K = 50/100/200, the FD Jacobian ratio, and `plan` with default options end to end.
// --quick: only ldlt and MUMPS (MUMPS for the first solve), on routes from searches stopped at
// their first solution, as benchmarks/done_when_13.sh runs it. --no-mumps: only ldlt;
// --warm-start-ipopt: other warm-start options for the mesh rounds (to compare them);
// --coarse-nodes: the coarse start's K (0: none); --no-warm-multipliers: re-solves from the last
// answer only, without its multipliers.
//
// It ends with one Markdown table per figure group; benchmarks/README.md quotes them.
#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "arguments.hpp"
#include "bench_collocation_done_when.hpp"
#include "omniplan/collocation/collocation.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/kinodynamic/kinodynamic.hpp"
#include "refinement_bench.hpp"

using namespace omniplan;

namespace {

using refinement_bench::format;
using refinement_bench::medianOr;

struct MapFigures {
  std::vector<double> ompl_duration, refined_duration, active_fraction, first_solve_time,
      refine_time, ball_duration;
  std::map<int, std::vector<double>> solve_time_by_k, refine_time_by_k;
  double fd_time = std::nan(""), fd_analytic_time = std::nan("");
  // K = 100 first solves: where the time goes (per seed), and the FD solve's cost per iteration.
  std::vector<double> iterations, ms_per_iteration, linear_share, variables, constraints;
  double fd_ms_per_iteration = std::nan(""), fd_linear_share = std::nan("");
  std::string fd_status;
  int failures = 0;
};

void printRefinement(const std::string& label, const RefinementResult& r) {
  std::printf("  %s: %s, %s, %d rounds, %d iterations, %.3f s, duration %.3f s, active %.0f%%\n",
              label.c_str(), r.success() ? "verified" : "FAILED", r.ipopt_status.c_str(),
              static_cast<int>(r.rounds.size()), r.iterations, r.solve_time,
              r.success() ? r.trajectory.duration() : std::nan(""), 100 * r.active_fraction);
  for (const RefinementRound& round : r.rounds)
    std::printf(
        "      K %d: %s, %d it, %.3f s, T %.4f s%s%s\n", round.intervals,
        round.ipopt_status.c_str(), round.iterations, round.ipopt_time, round.duration,
        round.verified ? ", verified" : "",
        round.worst_violation.empty()
            ? ""
            : (", worst " + round.worst_violation + " " + format(round.worst_amount, 4)).c_str());
  if (!r.success() && !r.message.empty()) std::printf("      %s\n", r.message.c_str());
  std::fflush(stdout);
}

struct GuessFigures {
  std::vector<double> iterations, duration;
  int failures = 0;
};

// Route against shortcut start, K = 100, per map over the seeds (table reprinted after each seed).
int compareGuesses(const std::vector<std::string>& maps, int seeds, double time_limit) {
  const std::vector<std::pair<std::string, InitialGuessKind>> kinds = {
      {"route", InitialGuessKind::Retimed}, {"shortcut", InitialGuessKind::Shortcut}};
  std::map<std::string, std::map<std::string, GuessFigures>> figures;
  std::vector<Map> loaded;
  for (const std::string& name : maps) loaded.push_back(loadMap(resolveMapFile(name)));
  for (int seed = 1; seed <= seeds; ++seed) {
    for (const Map& map : loaded) {
      std::printf("map %s", map.name.c_str());
      const std::optional<Trajectory> planned =
          refinement_bench::verifiedOmplTrajectory(map, seed, time_limit);
      if (!planned) continue;
      for (const auto& [label, kind] : kinds) {
        RefinementOptions options;
        options.initial_guess = kind;
        const RefinementResult r = refineTrajectory(map, *planned, options);
        printRefinement(label, r);
        GuessFigures& f = figures[map.name][label];
        if (!r.rounds.empty()) f.iterations.push_back(r.rounds.front().iterations);
        // Verified again here, independently of the refinement's own report.
        if (r.success() && verifyTrajectory(map, r.trajectory).passed)
          f.duration.push_back(r.trajectory.duration());
        else
          ++f.failures;
      }
    }
    std::printf(
        "\nafter seed %d: | map | start | first-solve iterations (median) | refined duration "
        "[s] (median) | spread over seeds | min–max [s] | verified |\n|---|---|---:|---:|---:|"
        "---|---:|\n",
        seed);
    for (const Map& map : loaded)
      for (const auto& kind : kinds) {
        const GuessFigures& f = figures[map.name][kind.first];
        double spread = std::nan(""), lo = std::nan(""), hi = std::nan("");
        if (!f.duration.empty()) {
          lo = *std::min_element(f.duration.begin(), f.duration.end());
          hi = *std::max_element(f.duration.begin(), f.duration.end());
          spread = (hi - lo) / lo;
        }
        std::printf(
            "| %s | %s | %s | %s | %s %% | %s–%s | %d/%d |\n", map.name.c_str(), kind.first.c_str(),
            format(medianOr(f.iterations), 0).c_str(), format(medianOr(f.duration), 3).c_str(),
            format(100 * spread, 1).c_str(), format(lo, 3).c_str(), format(hi, 3).c_str(),
            static_cast<int>(f.duration.size()), static_cast<int>(f.duration.size()) + f.failures);
      }
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> maps = refinement_bench::shippedMaps();
  int seeds = 5;
  std::vector<int> intervals = {50, 100, 200};
  bool finite_differences = true, ball = true, verbose = false, user_scaling = false,
       resampled = false, route = false, warm_start = true, compare_guesses = false,
       issue_figures = false, quick = false;
  int fd_seeds = 3, plan_seeds = 5;
  std::vector<int> plan_routes = {PlanOptions{}.routes};
  std::string ipopt_options;  // "name value" lines passed to every solve
  // --done-when: the mesh rounds' warm-start options instead of the default; no MUMPS runs;
  // the FD solve's CPU-time limit.
  std::optional<std::string> warm_start_options;
  bool with_mumps = true;
  double fd_max_cpu = 60;
  int coarse_intervals = RefinementOptions{}.coarse_intervals;
  bool warm_multipliers = true;
  double rate_weight = RefinementOptions{}.control_rate_weight;
  double time_limit = 30;
  LinearSolverKind linear_solver = LinearSolverKind::Ldlt;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    const bool has_value = i + 1 < argc;
    if (flag == "--user-scaling") {
      user_scaling = true;
    } else if (flag == "--resampled") {
      resampled = true;
    } else if (flag == "--route") {
      route = true;
    } else if (flag == "--compare-guesses") {
      compare_guesses = true;
    } else if (flag == "--done-when") {
      issue_figures = true;
    } else if (flag == "--quick") {
      quick = true;
    } else if (flag == "--fd-seeds" && has_value) {
      fd_seeds = std::atoi(argv[++i]);
    } else if (flag == "--warm-start-ipopt" && has_value) {
      warm_start_options = std::string(argv[++i]);
    } else if (flag == "--no-mumps") {
      with_mumps = false;
    } else if (flag == "--coarse-nodes" && has_value) {
      coarse_intervals = std::atoi(argv[++i]);
    } else if (flag == "--no-warm-multipliers") {
      warm_multipliers = false;
    } else if (flag == "--fd-max-cpu" && has_value) {
      fd_max_cpu = std::atof(argv[++i]);
    } else if (flag == "--plan-seeds" && has_value) {
      plan_seeds = std::atoi(argv[++i]);
    } else if (flag == "--plan-routes" && has_value) {
      plan_routes.clear();
      for (const std::string& n : bench_args::splitList(argv[++i]))
        plan_routes.push_back(std::atoi(n.c_str()));
    } else if (flag == "--rate-weight" && has_value) {
      rate_weight = std::atof(argv[++i]);
    } else if (flag == "--no-warm-start") {
      warm_start = false;
    } else if (flag == "--verbose") {
      verbose = true;
    } else if (flag == "--ipopt" && has_value) {
      ipopt_options += std::string(argv[++i]) + "\n";
    } else if (flag == "--linear-solver" && has_value) {
      try {
        linear_solver = parseLinearSolver(argv[++i], "--linear-solver");
      } catch (const InputError& e) {
        std::fprintf(stderr, "bench_collocation: %s\n", e.what());
        return 2;
      }
    } else if (flag == "--no-fd") {
      finite_differences = false;
    } else if (flag == "--no-ball") {
      ball = false;
    } else if (flag == "--maps" && has_value) {
      maps = bench_args::splitList(argv[++i]);
    } else if (flag == "--seeds" && has_value) {
      seeds = std::atoi(argv[++i]);
    } else if (flag == "--time-limit" && has_value) {
      time_limit = std::atof(argv[++i]);
    } else if (flag == "--intervals" && has_value) {
      intervals.clear();
      for (const std::string& k : bench_args::splitList(argv[++i]))
        intervals.push_back(std::atoi(k.c_str()));
    } else {
      std::fprintf(stderr,
                   "usage: bench_collocation [--maps a,b] [--seeds N] [--intervals 50,100,200] "
                   "[--no-fd] [--no-ball] [--time-limit S] [--verbose] [--ipopt 'name value'] "
                   "[--linear-solver ldlt|mumps] [--resampled | --route] [--compare-guesses] "
                   "[--done-when [--quick] [--fd-seeds N] [--fd-max-cpu S] [--plan-seeds N] "
                   "[--plan-routes 4,1] [--no-mumps] [--warm-start-ipopt 'name value\\n...'] "
                   "[--coarse-nodes K] [--no-warm-multipliers]]\n");
      return 2;
    }
  }

  std::map<std::string, MapFigures> figures;
  try {
    if (compare_guesses) return compareGuesses(maps, seeds, time_limit);
    if (issue_figures) {
      RefinementOptions base;
      if (warm_start_options) base.warm_start_ipopt_options = *warm_start_options;
      base.coarse_intervals = coarse_intervals;
      base.warm_start_multipliers = warm_multipliers;
      return done_when::run(maps, seeds, fd_seeds, plan_seeds, plan_routes, time_limit, quick,
                            fd_max_cpu, base, with_mumps);
    }
    for (const std::string& name : maps) {
      const Map map = loadMap(resolveMapFile(name));
      MapFigures& f = figures[name];
      std::printf("map %s\n", name.c_str());
      for (int seed = 1; seed <= seeds; ++seed) {
        const std::optional<Trajectory> planned =
            refinement_bench::verifiedOmplTrajectory(map, seed, time_limit);
        if (!planned) continue;
        const double ompl = planned->duration();
        for (int K : intervals) {
          if (K != 100 && seed > 1) continue;  // the growth with K: from the first seed
          RefinementOptions options;
          options.intervals = K;
          options.verbose = verbose;
          options.user_scaling = user_scaling;
          options.control_rate_weight = rate_weight;
          if (!warm_start) options.warm_start_ipopt_options.clear();
          if (resampled) options.initial_guess = InitialGuessKind::Resampled;
          if (route) options.initial_guess = InitialGuessKind::Retimed;
          options.ipopt_options = ipopt_options;
          options.linear_solver = linear_solver;
          const RefinementResult r = refineTrajectory(map, *planned, options);
          printRefinement("exact K " + std::to_string(K), r);
          if (!r.rounds.empty()) f.solve_time_by_k[K].push_back(r.firstSolveTime());
          f.refine_time_by_k[K].push_back(r.solve_time);
          if (K != 100) continue;
          if (!r.rounds.empty() && r.rounds.front().iterations > 0) {
            const RefinementRound& first = r.rounds.front();
            f.iterations.push_back(first.iterations);
            f.ms_per_iteration.push_back(1e3 * first.ipopt_time / first.iterations);
            f.linear_share.push_back(first.linear_system_time / first.ipopt_time);
            f.variables.push_back(first.variables);
            f.constraints.push_back(first.constraints);
          }
          if (!r.success()) {
            ++f.failures;
            continue;
          }
          f.ompl_duration.push_back(ompl);
          f.refined_duration.push_back(r.trajectory.duration());
          f.active_fraction.push_back(r.active_fraction);
          if (seed == 1 && finite_differences) {
            RefinementOptions fd = options;
            fd.finite_difference_jacobian = true;
            fd.max_mesh_rounds = 0;
            const RefinementResult slow = refineTrajectory(map, *planned, fd);
            printRefinement("finite-difference Jacobian K 100", slow);
            if (!slow.rounds.empty()) {
              f.fd_time = slow.rounds.front().ipopt_time;
              f.fd_analytic_time = r.rounds.front().ipopt_time;
              f.fd_status = slow.rounds.front().ipopt_status;
              const RefinementRound& first = slow.rounds.front();
              if (first.iterations > 0) {
                f.fd_ms_per_iteration = 1e3 * first.ipopt_time / first.iterations;
                f.fd_linear_share = first.linear_system_time / first.ipopt_time;
              }
            }
          }
          if (ball) {
            RefinementOptions b = options;
            b.condition = ReactionConstraintKind::Ball;
            const RefinementResult rb = refineTrajectory(map, *planned, b);
            printRefinement("ball K 100", rb);
            if (rb.success()) f.ball_duration.push_back(rb.trajectory.duration());
          }
        }
      }
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "bench_collocation: %s\n", e.what());
    return 1;
  }

  std::printf(
      "\n| map | OMPL duration [s] | refined [s] | shorter by | spread over seeds | "
      "active nodes | ball [s] | ball longer by | failures |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& name : maps) {
    const MapFigures& f = figures[name];
    const double ompl = medianOr(f.ompl_duration), refined = medianOr(f.refined_duration);
    double spread = std::nan("");
    if (!f.refined_duration.empty()) {
      const auto [lo, hi] =
          std::minmax_element(f.refined_duration.begin(), f.refined_duration.end());
      spread = (*hi - *lo) / *lo;
    }
    const double ball_time = medianOr(f.ball_duration);
    std::printf("| %s | %s | %s | %s %% | %s %% | %s %% | %s | %s %% | %d |\n", name.c_str(),
                format(ompl).c_str(), format(refined, 3).c_str(),
                format(100 * (1 - refined / ompl), 0).c_str(), format(100 * spread, 2).c_str(),
                format(100 * medianOr(f.active_fraction), 0).c_str(), format(ball_time, 3).c_str(),
                format(100 * (ball_time / refined - 1), 1).c_str(), f.failures);
  }
  std::printf(
      "\nSolve time (first Ipopt solve / whole refinement with mesh rounds), median over "
      "seeds [s]:\n\n| map |");
  for (int K : intervals) std::printf(" K = %d |", K);
  std::printf(" FD Jacobian K = 100 | FD / analytic |\n|---|");
  for (std::size_t i = 0; i < intervals.size(); ++i) std::printf("---:|");
  std::printf("---:|---:|\n");
  for (const std::string& name : maps) {
    MapFigures& f = figures[name];
    std::printf("| %s |", name.c_str());
    for (int K : intervals)
      std::printf(" %s / %s |", format(medianOr(f.solve_time_by_k[K]), 3).c_str(),
                  format(medianOr(f.refine_time_by_k[K]), 3).c_str());
    std::printf(" %s (%s) | %s |\n", format(f.fd_time, 2).c_str(), f.fd_status.c_str(),
                format(f.fd_time / f.fd_analytic_time, 0).c_str());
  }
  // Why the K = 100 solves take seconds: iterations times the cost of one, much of it the linear
  // solver's. The FD / analytic ratio per iteration is 1 + (FD Jacobian time) / (the rest of an
  // iteration).
  std::printf(
      "\nK = 100 first solve, where the time goes (medians over seeds; linear system: Ipopt's "
      "primal-dual solves, i.e. factorisations with inertia corrections, and back-solves):"
      "\n\n| map | variables | constraints | Ipopt iterations | ms per iteration | in linear "
      "system | FD Jacobian: ms per iteration | FD: in linear system |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& name : maps) {
    MapFigures& f = figures[name];
    std::printf(
        "| %s | %s | %s | %s | %s | %s %% | %s | %s %% |\n", name.c_str(),
        format(medianOr(f.variables), 0).c_str(), format(medianOr(f.constraints), 0).c_str(),
        format(medianOr(f.iterations), 0).c_str(), format(medianOr(f.ms_per_iteration), 1).c_str(),
        format(100 * medianOr(f.linear_share), 0).c_str(), format(f.fd_ms_per_iteration, 1).c_str(),
        format(100 * f.fd_linear_share, 0).c_str());
  }
  return 0;
}
