#pragma once
// A benchmark at a glance (docs/bench.md §1): per map family and planner, the success rate, the
// time to the first solution and to the verified refinement, and the refined duration relative
// to the best known; as a Markdown table, box plots (SVG) and `bench --json`.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "omniplan/bench/bench.hpp"

namespace omniplan::bench {

struct FamilySummary {
  std::string family;  // mapFamilyOf(map name)
  std::string planner;
  std::size_t maps = 0, runs = 0, solved = 0, verified = 0;
  double time_limit = 0;       // s, the largest of the family's experiments
  double success_rate = kNaN;  // verified / runs
  // s to the first exact solution; a run without one counts as ∞ (censored), so a percentile
  // that such runs reach is ∞ ("> time limit").
  double time_median = kNaN, time_p90 = kNaN;
  // s, the whole run (search, refinement, dense verification) until its verified trajectory; ∞
  // for a run that did not end verified.
  double verified_time_median = kNaN, verified_time_p90 = kNaN;
  // refined duration / the best known on its map (the shortest verified refined duration of any
  // run in the benchmark, every planner's), over verified runs: 1 is the best known.
  double relative_duration_median = kNaN, relative_duration_p90 = kNaN;
  double relative_duration_max = kNaN;
  // The finite values behind the figures, for the box plots.
  std::vector<double> times, verified_times, relative_durations;
};

// Families in order of first appearance, planners in the experiments' order.
std::vector<FamilySummary> summarizeFamilies(const std::vector<LoggedExperiment>& experiments);

// One Markdown table: a row per family and planner.
std::string familyTable(const std::vector<FamilySummary>& summaries);

// Box plots per planner of each family's time to first solution, time to the verified
// refinement and relative refined duration: a row of three panels per family.
std::string familyBoxplotSvg(const std::vector<FamilySummary>& summaries);

// "<out stem>.summary.svg", beside the logs.
std::string summarySvgFileFor(const std::string& out);

// What `omniplan bench --json` prints: the files, the run counts, the per-family summaries and
// each map's planner summaries (∞ as null: more runs than the fraction had no value).
nlohmann::json benchmarkJson(const BenchmarkResult& result,
                             const std::vector<FamilySummary>& summaries);

}  // namespace omniplan::bench
