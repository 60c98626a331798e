// The benchmark per map family: counts, censored times, durations relative to the best known,
// the table, the box plots and the JSON, on runs made by hand.
#include <catch2/catch.hpp>
#include <cmath>

#include "bench_test_runs.hpp"
#include "omniplan/bench/summary.hpp"

using namespace omniplan::bench;
using namespace omniplan::bench::test_runs;

namespace {

LoggedExperiment experiment(const std::string& name, std::vector<RunRecord> runs) {
  LoggedExperiment x;
  x.experiment.name = name;
  x.experiment.planners = {"SST", "RRT"};
  x.experiment.runs = std::move(runs);
  x.header.time_limit = 10;
  return x;
}

}  // namespace

TEST_CASE("family summaries: success, censored times, duration over the best known", "[bench]") {
  // Two cylinder maps and a hand-made one. verifiedRun(t): refined duration 5 + t, wall time 3.
  auto slow = verifiedRun(0, "RRT", 2, 3);
  slow.wall_time = 8;
  const std::vector<LoggedExperiment> experiments = {
      experiment("cylinders_001", {verifiedRun(0, "SST", 1, 1), verifiedRun(0, "SST", 2, 2),
                                   verifiedRun(0, "RRT", 1, 0.5), slow}),
      experiment("cylinders_002",
                 {verifiedRun(1, "SST", 1, 1), failedRun(1, "SST", 2, Outcome::NoSolution),
                  failedRun(1, "RRT", 1, Outcome::RefinementFailed),
                  failedRun(1, "RRT", 2, Outcome::NoSolution)}),
      experiment("corridor", {verifiedRun(2, "SST", 1, 1)})};
  const auto summaries = summarizeFamilies(experiments);
  REQUIRE(summaries.size() == 4);
  const FamilySummary& sst = summaries[0];
  CHECK(sst.family == "cylinders");
  CHECK(sst.planner == "SST");
  CHECK(sst.maps == 2);
  CHECK(sst.runs == 4);
  CHECK(sst.verified == 3);
  CHECK(sst.success_rate == Approx(0.75));
  // Times 1, 2, 1, ∞ → median 1.5, p90 ∞ (the censored run).
  CHECK(sst.time_median == Approx(1.5));
  CHECK(std::isinf(sst.time_p90));
  CHECK(sst.verified_time_median == Approx(3));
  // Map 1's best is RRT's 5.5 s: SST's 6 and 7 are 1.0909 and 1.2727; map 2's only one is 1.
  REQUIRE(sst.relative_durations.size() == 3);
  CHECK(sst.relative_duration_max == Approx(7 / 5.5));
  CHECK(sst.relative_duration_median == Approx(6 / 5.5));
  const FamilySummary& rrt = summaries[1];
  CHECK(rrt.planner == "RRT");
  CHECK(rrt.verified == 2);
  CHECK(rrt.success_rate == Approx(0.5));
  // 3, 8, ∞, ∞: half the runs did not end verified, so the median is beyond them too.
  CHECK(std::isinf(rrt.verified_time_median));
  CHECK(rrt.verified_times == std::vector<double>{3, 8});
  CHECK(rrt.relative_duration_median == Approx((1 + 8 / 5.5) / 2));
  CHECK(summaries[2].family == "corridor");
  CHECK(summaries[3].runs == 0);
  CHECK(std::isnan(summaries[3].success_rate));

  const std::string md = familyTable(summaries);
  CHECK(md.find("| cylinders | SST | 2 | 4 | 3 | 3 | 75.0 % | 1.5 | > 10 | 3 |") !=
        std::string::npos);
  CHECK(md.find("| corridor | RRT | 1 | 0 | 0 | 0 | – |") != std::string::npos);

  const std::string svg = familyBoxplotSvg(summaries);
  auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (std::size_t p = 0; (p = svg.find(what, p)) != std::string::npos; ++p) ++n;
    return n;
  };
  CHECK(count("cylinders: 2 maps") == 1);
  CHECK(count("corridor: 1 map<") == 1);
  CHECK(count("3/4 verified") == 1);
  CHECK(count("Refined duration / best known") == 2);

  BenchmarkResult result;
  for (const auto& x : experiments) result.experiments.push_back(x);
  const auto j = benchmarkJson(result, summaries);
  CHECK(j["families"][0]["success_rate"] == 0.75);
  CHECK(j["families"][0]["time_p90"].is_null());  // ∞: more than 10 % without a solution
  CHECK(j["maps"].size() == 3);
  CHECK(j["maps"][1]["family"] == "cylinders");
  CHECK(j["maps"][1]["planners"][1]["verified"] == 0);
}
