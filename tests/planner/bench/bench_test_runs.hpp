#pragma once
// Run records made by hand for the bench tests (test_bench.cpp, test_bench_log.cpp).
#include <string>

#include "omniplan/bench/bench.hpp"

namespace omniplan::bench::test_runs {

inline RunRecord run(std::size_t map, const std::string& planner, unsigned long seed,
                     Outcome outcome) {
  RunRecord r;
  r.map = map;
  r.planner = planner;
  r.seed = seed;
  r.outcome = outcome;
  return r;
}

inline RunRecord verifiedRun(std::size_t map, const std::string& planner, unsigned long seed,
                             double t) {
  RunRecord r = run(map, planner, seed, Outcome::Verified);
  r.planner_status = 6;
  r.solved = true;
  r.time = t;
  r.kinodynamic_duration = 10 + t;
  r.solution_length = 3;
  r.solution_segments = 12;
  r.min_margin_kinodynamic = 0.5;
  r.refined_duration = 5 + t;
  r.refinement_time = 1.5;
  r.ipopt_status = "Solve_Succeeded";
  r.min_margin_refined = 0.01 * static_cast<double>(seed);
  r.verification_passed = true;
  r.memory_mb = 40;
  r.wall_time = 3;
  r.exit_code = 0;
  return r;
}

inline RunRecord failedRun(std::size_t map, const std::string& planner, unsigned long seed,
                           Outcome o) {
  RunRecord r = run(map, planner, seed, o);
  r.exit_code = o == Outcome::Timeout ? -1 : 3;
  return r;
}

}  // namespace omniplan::bench::test_runs
