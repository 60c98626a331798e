// KKT linear solver benchmark (not a test): MUMPS against our LDLᵀ (ldlt, behind Ipopt's MA27
// hook, with and without its static regularisation and δ_w = 0 skip) on the same OMPL
// trajectories, in one run. Per map and SST seed: one OMPL trajectory, then the refinement from
// it with each variant (their order rotates with the seed), reporting medians over the seeds of
//   - the first Ipopt solve: wall time, iterations, ms per iteration, share in the linear
//     system, and for ldlt the numeric factorisations and skipped δ_w = 0 trials per iteration;
//   - the whole refinement (mesh rounds included): wall time, refined duration T, the largest
//     |T − T_mumps| / T_mumps over the seeds, and how many refined trajectories pass the dense
//     verification (checked here again, independently of the refinement's own check).
//
//   bench_kkt [--maps a,b] [--seeds N] [--plan-time S] [--intervals K]
//             [--variants mumps,ldlt-plain,ldlt-reg,ldlt-skip,ldlt-reg-skip]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "arguments.hpp"
#include "omniplan/collocation/collocation.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/error.hpp"
#include "refinement_bench.hpp"

using namespace omniplan;
using refinement_bench::format;
using refinement_bench::medianOr;

namespace {

struct Variant {
  std::string name;
  LinearSolverKind solver = LinearSolverKind::Ldlt;
  bool static_regularisation = false, skip_doomed_trial = false;
};

Variant parseVariant(const std::string& name) {
  Variant v{name};
  if (name == "mumps") {
    v.solver = LinearSolverKind::Mumps;
  } else if (name == "ldlt-plain") {
  } else if (name == "ldlt-reg") {
    v.static_regularisation = true;
  } else if (name == "ldlt-skip") {
    v.skip_doomed_trial = true;
  } else if (name == "ldlt-reg-skip") {
    v.static_regularisation = v.skip_doomed_trial = true;
  } else {
    throw InputError("--variants", "unknown variant " + name);
  }
  return v;
}

struct Figures {
  std::vector<double> first_solve, iterations, ms_per_iteration, linear_share,
      factorizations_per_iteration, skipped_per_iteration, refine_time, duration;
  int runs = 0, verified = 0, fallbacks = 0;
  double worst_difference = 0;  // max over seeds of |T − T_mumps| / T_mumps
};

RefinementResult refine(const Map& map, const Trajectory& initial, int intervals,
                        const Variant& variant, Figures& f) {
  RefinementOptions options;
  options.intervals = intervals;
  options.linear_solver = variant.solver;
  options.ldlt_static_regularisation = variant.static_regularisation;
  options.ldlt_skip_doomed_trial = variant.skip_doomed_trial;
  const RefinementResult r = refineTrajectory(map, initial, options);
  ++f.runs;
  if (!r.rounds.empty() && r.rounds.front().iterations > 0) {
    const RefinementRound& first = r.rounds.front();
    f.first_solve.push_back(r.firstSolveTime());
    f.iterations.push_back(first.iterations);
    f.ms_per_iteration.push_back(1e3 * first.ipopt_time / first.iterations);
    f.linear_share.push_back(first.linear_system_time / first.ipopt_time);
    if (first.linear_solver == "ldlt") {
      f.factorizations_per_iteration.push_back(double(first.factorizations) / first.iterations);
      f.skipped_per_iteration.push_back(double(first.skipped_factorizations) / first.iterations);
    }
  }
  f.refine_time.push_back(r.solve_time);
  if (r.mumps_fallback) ++f.fallbacks;
  const bool verified = r.success() && verifyTrajectory(map, r.trajectory).passed;
  if (verified) {
    ++f.verified;
    f.duration.push_back(r.trajectory.duration());
  }
  const RefinementRound* first = r.rounds.empty() ? nullptr : &r.rounds.front();
  std::printf("  %-13s %s, %s, %zu rounds, %d it, first %.3f s (%s ms/it", variant.name.c_str(),
              verified ? "verified" : "FAILED", r.ipopt_status.c_str(), r.rounds.size(),
              r.iterations, first ? first->ipopt_time : std::nan(""),
              first && first->iterations > 0
                  ? format(1e3 * first->ipopt_time / first->iterations, 1).c_str()
                  : "-");
  if (first && first->linear_solver == "ldlt")
    std::printf(", %ld factorisations, %ld skipped", first->factorizations,
                first->skipped_factorizations);
  std::printf("), whole %.3f s, T %.4f s%s\n", r.solve_time,
              r.success() ? r.trajectory.duration() : std::nan(""),
              r.mumps_fallback ? (", MUMPS fallback: " + r.fallback_reason).c_str() : "");
  if (!r.success()) std::printf("      %s\n", r.message.c_str());
  std::fflush(stdout);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> maps = refinement_bench::shippedMaps();
  std::vector<Variant> variants;
  int seeds = 10, intervals = 100;
  double plan_time = 10;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string flag = argv[i];
      const bool has_value = i + 1 < argc;
      if (flag == "--maps" && has_value) {
        maps = bench_args::splitList(argv[++i]);
      } else if (flag == "--seeds" && has_value) {
        seeds = std::atoi(argv[++i]);
      } else if (flag == "--plan-time" && has_value) {
        plan_time = std::atof(argv[++i]);
      } else if (flag == "--intervals" && has_value) {
        intervals = std::atoi(argv[++i]);
      } else if (flag == "--variants" && has_value) {
        for (const std::string& name : bench_args::splitList(argv[++i]))
          variants.push_back(parseVariant(name));
      } else {
        std::fprintf(stderr,
                     "usage: bench_kkt [--maps a,b] [--seeds N] [--plan-time S] [--intervals K] "
                     "[--variants mumps,ldlt-plain,ldlt-reg,ldlt-skip,ldlt-reg-skip]\n");
        return 2;
      }
    }
    if (variants.empty())
      for (const char* name : {"mumps", "ldlt-plain", "ldlt-reg", "ldlt-reg-skip"})
        variants.push_back(parseVariant(name));
  } catch (const InputError& e) {
    std::fprintf(stderr, "bench_kkt: %s\n", e.what());
    return 2;
  }
  std::map<std::string, std::vector<Figures>> figures;  // per map, per variant
  const auto start = timing::Clock::now();
  try {
    for (const std::string& name : maps) {
      const Map map = loadMap(resolveMapFile(name));
      std::vector<Figures>& f = figures[name];
      f.resize(variants.size());
      std::printf("map %s\n", name.c_str());
      for (int seed = 1; seed <= seeds; ++seed) {
        const std::optional<Trajectory> planned =
            refinement_bench::verifiedOmplTrajectory(map, seed, plan_time);
        if (!planned) continue;
        // Rotate the order, so that no variant always runs first (or on a warmer machine).
        std::vector<double> durations(variants.size(), std::nan(""));
        for (std::size_t j = 0; j < variants.size(); ++j) {
          const std::size_t v = (j + seed) % variants.size();
          const RefinementResult r = refine(map, *planned, intervals, variants[v], f[v]);
          if (r.success()) durations[v] = r.trajectory.duration();
        }
        for (std::size_t v = 0; v < variants.size(); ++v)
          if (std::isfinite(durations[v]) && std::isfinite(durations[0]))
            f[v].worst_difference =
                std::max(f[v].worst_difference, std::abs(durations[v] / durations[0] - 1));
      }
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "bench_kkt: %s\n", e.what());
    return 1;
  }

  std::printf(
      "\nK = %d, SST seeds 1-%d (%g s), %.0f s in all. First Ipopt solve and whole refinement, "
      "medians over the seeds; T difference: the largest over the seeds against %s.\n\n"
      "| map | variant | first solve [s] | ms per iteration | iterations | in linear system | "
      "factorisations per iteration | skipped per iteration | refinement [s] | refined T [s] | "
      "T difference | verified | MUMPS fallbacks |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
      intervals, seeds, plan_time, timing::secondsSince(start), variants.front().name.c_str());
  for (const std::string& name : maps)
    for (std::size_t v = 0; v < variants.size(); ++v) {
      const Figures& f = figures[name][v];
      std::printf(
          "| %s | %s | %s | %s | %s | %s %% | %s | %s | %s | %s | %s %% | %d/%d | %d |\n",
          name.c_str(), variants[v].name.c_str(), format(medianOr(f.first_solve), 3).c_str(),
          format(medianOr(f.ms_per_iteration), 1).c_str(),
          format(medianOr(f.iterations), 0).c_str(),
          format(100 * medianOr(f.linear_share), 0).c_str(),
          format(medianOr(f.factorizations_per_iteration), 2).c_str(),
          format(medianOr(f.skipped_per_iteration), 2).c_str(),
          format(medianOr(f.refine_time), 2).c_str(), format(medianOr(f.duration), 3).c_str(),
          format(100 * f.worst_difference, 2).c_str(), f.verified, f.runs, f.fallbacks);
    }
  return 0;
}
