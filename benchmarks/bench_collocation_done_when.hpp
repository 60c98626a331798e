#pragma once
// bench_collocation --done-when: issue 13's "Done when" figures in one run (benchmarks/README.md).
// Per map, over SST seeds 1..N (the verified OMPL trajectory of each), K = 100 unless noted:
//   - first Ipopt solve and whole refinement (mesh rounds) with ldlt, and with MUMPS, and the
//     MUMPS / ldlt ratio of the medians;
//   - ldlt without the skip of the doomed δ_w = 0 trial (first solve);
//   - the start guesses: shortcut (default), route, resampled (first-solve iterations, time and
//     refined duration);
//   - K = 50 and K = 200 (first solve, whole refinement);
//   - Ipopt's finite-difference Jacobian against ours, one first solve each from the ldlt run's
//     options (seeds 1..fd_seeds, CPU seconds, FD limited to fd_max_cpu by Ipopt's max_cpu_time,
//     which counts the solve's wall-clock seconds, ipopt_clock.hpp): the median of the
//     per-solve ratios, ">= m" when a lower bound entered (compareFd);
// then `plan MAP` with default options (planTrajectory, writing both outputs) over seeds
// 1..plan_seeds for each --plan-routes value: refined durations, their spread, wall time.
#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "omniplan/collocation/collocation.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/planner/plan.hpp"
#include "refinement_bench.hpp"
#include "timing.hpp"

namespace omniplan::done_when {

using refinement_bench::format;
using refinement_bench::medianOr;

inline std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

struct Variant {
  std::vector<double> first_solve, whole, iterations, duration;
  int failures = 0;
};

// Ipopt's finite-difference Jacobian against ours on one seed's first solve, both from the same
// RefinementOptions, in CPU seconds. A per-solve ratio only when both converged; when FD stopped
// at its iteration or time limit, FD / ours is a lower bound (it needed at least that long);
// when it failed otherwise, only the per-iteration ratio means anything.
struct FdComparison {
  std::string fd_status;
  int fd_iterations = 0, our_iterations = 0;
  double fd_cpu = std::nan(""), our_cpu = std::nan("");
  bool per_solve = false, lower_bound = false;
  double ratio() const { return fd_cpu / our_cpu; }
  double perIterationRatio() const {
    return (fd_cpu / std::max(fd_iterations, 1)) / (our_cpu / std::max(our_iterations, 1));
  }
};

// The first solve's record of a refinement: its coarse start and first round together (CPU,
// iterations), the status of the one that ended it.
struct FirstSolve {
  std::optional<SolveStatus> status;  // none: no solve
  std::string ipopt_status;
  double cpu = std::nan("");
  int iterations = 0;
};
inline FirstSolve firstSolveOf(const RefinementResult& r) {
  FirstSolve f;
  if (r.coarse_start) {
    f.iterations = r.coarse_start->iterations;
    f.status = r.coarse_start->status;
    f.ipopt_status = r.coarse_start->ipopt_status;
  }
  if (!r.rounds.empty()) {
    f.iterations += r.rounds.front().iterations;
    f.status = r.rounds.front().status;
    f.ipopt_status = r.rounds.front().ipopt_status;
  }
  if (r.coarse_start || !r.rounds.empty()) f.cpu = r.firstSolveCpuTime();
  return f;
}

inline FdComparison compareFd(const Map& map, const Trajectory& planned,
                              const RefinementOptions& ours, const FirstSolve& our_first,
                              double fd_max_cpu) {
  RefinementOptions fd = ours;
  fd.finite_difference_jacobian = true;
  fd.max_mesh_rounds = 0;
  fd.max_cpu_time = fd_max_cpu;
  fd.time_limit = 0;
  const RefinementResult slow = refineTrajectory(map, planned, fd);
  FdComparison c;
  c.our_cpu = our_first.cpu;
  c.our_iterations = our_first.iterations;
  const FirstSolve first = firstSolveOf(slow);
  if (!first.status) {
    c.fd_status = slow.ipopt_status.empty() ? "no solve" : slow.ipopt_status;
    return c;
  }
  c.fd_status = first.ipopt_status;
  c.fd_cpu = first.cpu;
  c.fd_iterations = first.iterations;
  // A coarse start stopped by its limit stops the FD first solve there (its round then starts
  // from the guess): a lower bound as well.
  const bool coarse_stopped =
      slow.coarse_start && slow.coarse_start->status != SolveStatus::kConverged;
  const SolveStatus limit = coarse_stopped ? slow.coarse_start->status : *first.status;
  const bool ours_converged = our_first.status == SolveStatus::kConverged;
  c.per_solve = ours_converged && !coarse_stopped && *first.status == SolveStatus::kConverged;
  c.lower_bound =
      ours_converged && (limit == SolveStatus::kTimeLimit || limit == SolveStatus::kIterationLimit);
  return c;
}

// The per-solve figure of a map: the median of the per-solve ratios and lower bounds (">= m"
// when any entered as a lower bound: the median is then at least m), and the seeds whose FD
// solve failed early (only per iteration).
inline std::string fdCell(const std::vector<FdComparison>& runs) {
  std::vector<double> ratios;
  bool bound = false;
  int early = 0;
  for (const FdComparison& c : runs) {
    if (c.per_solve || c.lower_bound) {
      ratios.push_back(c.ratio());
      bound = bound || c.lower_bound;
    } else {
      ++early;
    }
  }
  std::string cell = ratios.empty() ? "-" : (bound ? ">= " : "") + format(medianOr(ratios), 0);
  if (early > 0) cell += " (" + std::to_string(early) + " FD failed early)";
  return cell;
}

struct PlanFigures {
  std::vector<double> duration, wall;
  std::vector<int> chosen_seed;
  int failures = 0;
};

inline double spreadOf(const std::vector<double>& values) {
  if (values.empty()) return std::nan("");
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  return (*hi - *lo) / *lo;
}

// Where the whole refinement's CPU time goes: each round's solve, and the rest (first guess,
// dense verification after each round, mesh decisions).
inline void printRounds(const RefinementResult& r) {
  double in_solves = 0;
  if (r.coarse_start) {
    const RefinementRound& c = *r.coarse_start;
    in_solves += c.ipopt_cpu_time;
    std::printf("      coarse start K %d: %d it, %.3f s CPU, %s, T %.4f s\n", c.intervals,
                c.iterations, c.ipopt_cpu_time, c.ipopt_status.c_str(), c.duration);
  }
  for (const RefinementRound& round : r.rounds) {
    in_solves += round.ipopt_cpu_time;
    std::printf(
        "      K %d: %d it, %.3f s CPU (%.0f %% linear system), %ld factorisations, T "
        "%.4f s%s\n",
        round.intervals, round.iterations, round.ipopt_cpu_time,
        100 * round.linear_system_time / round.ipopt_time, round.factorizations, round.duration,
        round.verified ? ", verified"
                       : (", replay: " + round.worst_violation + " by " +
                          fmt::format("{:.3g}", round.worst_amount))
                             .c_str());
  }
  std::printf("      whole %.3f s CPU, outside the solves %.3f s\n", r.cpu_time,
              r.cpu_time - in_solves);
}

// quick (benchmarks/done_when_13.sh): routes from searches stopped at their first solution (as
// plan's), only ldlt and MUMPS, MUMPS for the first solve only (its "whole" column is then the
// first solve too).
inline int run(const std::vector<std::string>& maps, int seeds, int fd_seeds, int plan_seeds,
               const std::vector<int>& plan_routes, double time_limit, bool quick = false,
               double fd_max_cpu = 60, const RefinementOptions& base = {}, bool with_mumps = true) {
  std::printf("load average at start: %s\n", loadAverage().c_str());
  const std::vector<std::string> variants =
      quick
          ? (with_mumps ? std::vector<std::string>{"ldlt", "mumps"}
                        : std::vector<std::string>{"ldlt"})
          : std::vector<std::string>{
                "ldlt", "mumps", "ldlt no skip", "route start", "resampled start", "K 50", "K 200"};
  std::map<std::string, std::map<std::string, Variant>> figures;
  std::map<std::string, std::vector<FdComparison>> fd_runs;
  std::map<std::string, std::map<int, PlanFigures>> plans;
  const std::string scratch =
      (std::filesystem::temp_directory_path() / "omniplan_done_when").string();
  for (const std::string& name : maps) {
    const Map map = loadMap(resolveMapFile(name));
    std::printf("map %s\n", name.c_str());
    for (int seed = 1; seed <= seeds; ++seed) {
      const std::optional<Trajectory> planned =
          refinement_bench::verifiedOmplTrajectory(map, seed, time_limit, quick);
      if (!planned) continue;
      std::optional<FirstSolve> ldlt_first;
      bool ldlt_failed = false;
      RefinementOptions ldlt_options;
      for (const std::string& variant : variants) {
        RefinementOptions options = base;
        if (variant == "mumps") options.linear_solver = LinearSolverKind::Mumps;
        if (variant == "mumps" && quick) options.max_mesh_rounds = 0;
        if (variant == "ldlt no skip") options.ldlt_skip_doomed_trial = false;
        if (variant == "route start") options.initial_guess = InitialGuessKind::Retimed;
        if (variant == "resampled start") options.initial_guess = InitialGuessKind::Resampled;
        if (variant == "K 50") options.intervals = 50;
        if (variant == "K 200") options.intervals = 200;
        const RefinementResult r = refineTrajectory(map, *planned, options);
        Variant& v = figures[name][variant];
        if (!r.rounds.empty()) {
          v.first_solve.push_back(r.firstSolveTime());
          v.iterations.push_back(firstSolveOf(r).iterations);
        }
        v.whole.push_back(r.solve_time);
        if (r.success() && verifyTrajectory(map, r.trajectory).passed)
          v.duration.push_back(r.trajectory.duration());
        else
          ++v.failures;
        if (variant == "ldlt" && !r.rounds.empty()) {
          ldlt_first = firstSolveOf(r);
          ldlt_failed = !r.rounds.front().ldlt_failure.empty();
          ldlt_options = options;
        }
        std::printf("  %-16s %s, first solve %s s (%d it), whole %s s, T %s s%s\n", variant.c_str(),
                    r.success() ? "verified" : "FAILED",
                    format(r.rounds.empty() ? std::nan("") : r.firstSolveTime(), 3).c_str(),
                    firstSolveOf(r).iterations, format(r.solve_time, 3).c_str(),
                    format(r.success() ? r.trajectory.duration() : std::nan(""), 3).c_str(),
                    r.mumps_fallback ? " (MUMPS fallback)" : "");
        if (variant == "ldlt") printRounds(r);
      }
      // Ours must be an ldlt solve (not a MUMPS retry) for the comparison.
      if (seed <= fd_seeds && ldlt_first && !ldlt_failed) {
        const FdComparison c = compareFd(map, *planned, ldlt_options, *ldlt_first, fd_max_cpu);
        fd_runs[name].push_back(c);
        std::printf(
            "  FD Jacobian      %s, one solve %.3f s CPU (%d it) against ours %.3f s (%d "
            "it): %s%.1fx per solve, %.1fx per iteration\n",
            c.fd_status.c_str(), c.fd_cpu, c.fd_iterations, c.our_cpu, c.our_iterations,
            c.per_solve ? "" : (c.lower_bound ? ">= " : "(not a per-solve ratio) "), c.ratio(),
            c.perIterationRatio());
      }
      std::fflush(stdout);
    }
    for (int routes : plan_routes)
      for (int seed = 1; seed <= plan_seeds; ++seed) {
        PlanOptions options;  // the defaults of `omniplan plan`
        options.seed = static_cast<unsigned long>(seed);
        options.routes = routes;
        const PlanOutputs outputs{scratch + "_trajectory.json", scratch + "_report.svg"};
        const auto start = timing::Clock::now();
        const PlanResult r = planTrajectory(map, options);
        writePlanOutputs(map, r, outputs);
        const double wall = timing::secondsSince(start);
        PlanFigures& p = plans[name][routes];
        p.wall.push_back(wall);
        const bool refined = r.status == PlanStatus::kVerified && r.trajectory.stage == "refined";
        if (refined) {
          p.duration.push_back(r.trajectory.duration());
          p.chosen_seed.push_back(static_cast<int>(r.trajectory.seed));
        } else {
          ++p.failures;
        }
        std::printf("  plan --routes %d --seed %d: %s, T %s s (candidate seed %lu), %.2f s wall\n",
                    routes, seed, refined ? "refined, verified" : "NOT refined",
                    format(refined ? r.trajectory.duration() : std::nan(""), 3).c_str(),
                    r.trajectory.seed, wall);
        std::fflush(stdout);
      }
  }
  std::printf("load average at the end: %s\n", loadAverage().c_str());

  std::printf(
      "\nK = 100, medians over seeds [s]: first solve ldlt / MUMPS (ratio), whole refinement "
      "ldlt / MUMPS, first solve without the skip, FD Jacobian / ours per solve (median ratio):"
      "\n\n| map | first solve ldlt | first solve MUMPS | MUMPS / ldlt | whole ldlt | whole "
      "MUMPS | ldlt no skip | FD / ours | verified ldlt |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& name : maps) {
    auto& f = figures[name];
    const double ldlt = medianOr(f["ldlt"].first_solve), mumps = medianOr(f["mumps"].first_solve);
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %d/%d |\n", name.c_str(),
                format(ldlt, 3).c_str(), format(mumps, 3).c_str(), format(mumps / ldlt, 1).c_str(),
                format(medianOr(f["ldlt"].whole), 3).c_str(),
                format(medianOr(f["mumps"].whole), 3).c_str(),
                format(medianOr(f["ldlt no skip"].first_solve), 3).c_str(),
                fdCell(fd_runs[name]).c_str(), static_cast<int>(f["ldlt"].duration.size()),
                static_cast<int>(f["ldlt"].duration.size()) + f["ldlt"].failures);
  }
  std::printf(
      "\nStart guesses and K (medians over seeds): first-solve iterations, first solve [s], "
      "refined duration [s]; K = 50 / 200: first solve / whole [s]:\n\n| map | shortcut | route "
      "| resampled | K = 50 | K = 200 |\n|---|---|---|---|---|---|\n");
  auto guess = [&](const Variant& v) {
    return format(medianOr(v.iterations), 0) + " it, " + format(medianOr(v.first_solve), 3) +
           " s, T " + format(medianOr(v.duration), 3);
  };
  for (const std::string& name : maps) {
    auto& f = figures[name];
    std::printf("| %s | %s | %s | %s | %s / %s | %s / %s |\n", name.c_str(),
                guess(f["ldlt"]).c_str(), guess(f["route start"]).c_str(),
                guess(f["resampled start"]).c_str(),
                format(medianOr(f["K 50"].first_solve), 3).c_str(),
                format(medianOr(f["K 50"].whole), 3).c_str(),
                format(medianOr(f["K 200"].first_solve), 3).c_str(),
                format(medianOr(f["K 200"].whole), 3).c_str());
  }
  std::printf(
      "\n`plan MAP` (defaults), over seeds 1–%d: refined durations, spread (max − min) / min, "
      "wall time of planTrajectory + outputs:\n\n| map | routes | refined [s] min–max | spread "
      "| chosen seeds | wall median [s] | wall max [s] | not refined |\n"
      "|---|---:|---|---:|---|---:|---:|---:|\n",
      plan_seeds);
  for (const std::string& name : maps)
    for (int routes : plan_routes) {
      const PlanFigures& p = plans[name][routes];
      std::string chosen;
      for (int s : p.chosen_seed) chosen += (chosen.empty() ? "" : ",") + std::to_string(s);
      const double lo = p.duration.empty()
                            ? std::nan("")
                            : *std::min_element(p.duration.begin(), p.duration.end());
      const double hi = p.duration.empty()
                            ? std::nan("")
                            : *std::max_element(p.duration.begin(), p.duration.end());
      std::printf(
          "| %s | %d | %s–%s | %s %% | %s | %s | %s | %d |\n", name.c_str(), routes,
          format(lo, 3).c_str(), format(hi, 3).c_str(),
          format(100 * spreadOf(p.duration), 1).c_str(), chosen.c_str(),
          format(medianOr(p.wall), 2).c_str(),
          format(p.wall.empty() ? std::nan("") : *std::max_element(p.wall.begin(), p.wall.end()), 2)
              .c_str(),
          p.failures);
    }
  return 0;
}

}  // namespace omniplan::done_when
