#pragma once
// What the refinement benchmarks (bench_collocation, bench_kkt) share: the shipped maps, the
// verified OMPL trajectory of a seed to refine, and the table formatting.
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "omniplan/core/verify.hpp"
#include "omniplan/kinodynamic/kinodynamic.hpp"
#include "timing.hpp"

namespace omniplan::refinement_bench {

inline std::vector<std::string> shippedMaps() {
  return {"open_field", "pillar", "slalom", "corridor", "cluttered", "hairpin"};
}

// "-" for NaN (no value), else fixed with `digits` decimals.
inline std::string format(double value, int digits = 2) {
  if (!std::isfinite(value)) return "-";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

inline double medianOr(const std::vector<double>& values) {
  return values.empty() ? std::nan("") : timing::median(values);
}

// SST's trajectory for `seed` within `time_limit` s, if it passes verification (the line
// " seed N: OMPL T s", or why not, on stdout).
// first_solution: SST stops at its first solution, as `plan`'s searches do by default.
inline std::optional<Trajectory> verifiedOmplTrajectory(const Map& map, int seed, double time_limit,
                                                        bool first_solution = false) {
  KinodynamicOptions kino;
  kino.seed = seed;
  kino.time_limit = time_limit;
  if (first_solution) {
    kino.improvement_ratio = 0;
    kino.min_improvement_iterations = 0;
  }
  const KinodynamicResult planned = planKinodynamic(map, kino);
  if (planned.status != KinodynamicStatus::kSolved ||
      !verifyTrajectory(map, planned.trajectory).passed) {
    std::printf("  seed %d: no verified OMPL trajectory\n", seed);
    return std::nullopt;
  }
  std::printf(" seed %d: OMPL %.3f s\n", seed, planned.trajectory.duration());
  return planned.trajectory;
}

}  // namespace omniplan::refinement_bench
