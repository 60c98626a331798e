// The benchmark's parts: run slicing, statistics, the subprocess runner and the run record
// (the OMPL log and the reports: test_bench_log.cpp).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include <unistd.h>

#include "omniplan/bench/bench.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/planner/plan_summary.hpp"
#include "planner/bench/bench_test_runs.hpp"

namespace fs = std::filesystem;
using namespace omniplan;
using namespace omniplan::bench;
using namespace omniplan::bench::test_runs;

TEST_CASE("enumerateRuns lists every (map, planner, seed) once, seeds 1..N", "[bench]") {
  const std::vector<std::string> planners = {"SST", "RRT", "EST"};
  const auto runs = enumerateRuns(4, planners, 5);
  REQUIRE(runs.size() == 4 * 3 * 5);
  std::set<std::tuple<std::size_t, std::string, unsigned long>> seen;
  for (const auto& r : runs) {
    CHECK(r.map < 4);
    CHECK(r.seed >= 1);
    CHECK(r.seed <= 5);
    seen.insert({r.map, r.planner, r.seed});
  }
  CHECK(seen.size() == runs.size());
  CHECK(enumerateRuns(2, planners, 0).empty());
}

TEST_CASE("shards are disjoint, balanced, and together are the whole benchmark", "[bench]") {
  const auto all = enumerateRuns(6, {"SST", "RRT", "KPIECE1", "EST", "PDST"}, 10);
  for (int n : {1, 2, 3, 7, 300, 301}) {
    std::multiset<std::tuple<std::size_t, std::string, unsigned long>> together;
    std::size_t smallest = all.size(), largest = 0;
    for (int i = 1; i <= n; ++i) {
      const auto slice = shardRuns(all, {i, n});
      smallest = std::min(smallest, slice.size());
      largest = std::max(largest, slice.size());
      for (const auto& r : slice) together.insert({r.map, r.planner, r.seed});
    }
    INFO("N = " << n);
    CHECK(together.size() == all.size());  // no run twice (multiset) ...
    std::set<std::tuple<std::size_t, std::string, unsigned long>> distinct(together.begin(),
                                                                           together.end());
    CHECK(distinct.size() == all.size());  // ... and none missing
    CHECK(largest - smallest <= 1);
  }
  // Shard 1/2 and 2/2 of a small benchmark, compared by hand.
  const auto small = enumerateRuns(1, {"SST", "RRT"}, 2);  // SST1 SST2 RRT1 RRT2
  const auto a = shardRuns(small, {1, 2}), b = shardRuns(small, {2, 2});
  REQUIRE(a.size() == 2);
  REQUIRE(b.size() == 2);
  CHECK((a[0].planner == "SST" && a[0].seed == 1 && a[1].planner == "RRT" && a[1].seed == 1));
  CHECK((b[0].planner == "SST" && b[0].seed == 2 && b[1].planner == "RRT" && b[1].seed == 2));
}

TEST_CASE("parseShard accepts I/N and names --shard otherwise", "[bench]") {
  const Shard s = parseShard("3/8");
  CHECK(s.index == 3);
  CHECK(s.count == 8);
  for (const char* bad : {"0/3", "4/3", "a/b", "3", "", "1/0", "-1/2", "1/2/3", " 1/2"}) {
    INFO(bad);
    try {
      parseShard(bad);
      FAIL("accepted");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).rfind("shard: ", 0) == 0);
      CHECK(e.kind() == InputError::Kind::kOption);
    }
  }
}

TEST_CASE("percentile interpolates order statistics as numpy does", "[bench]") {
  CHECK(percentile({1, 2, 3, 4}, 0.9) == Approx(3.7));  // numpy.percentile([1,2,3,4], 90)
  CHECK(percentile({4, 1, 3, 2}, 0.25) == Approx(1.75));
  CHECK(median({5, 1, 3}) == 3);
  CHECK(median({5, 1, 3, 2}) == Approx(2.5));
  CHECK(std::isnan(median({})));
  CHECK(median({kNaN, 2.0}) == 2);  // no value is not a value
  // Censored: runs without a solution count as ∞.
  CHECK(median({1, 2, kInfinity}) == 2);
  CHECK(std::isinf(median({1, kInfinity, kInfinity})));
  CHECK(std::isinf(percentile({1, 2, 3, kInfinity}, 0.9)));
  // Against a brute-force definition: the piecewise-linear curve through (i/(n-1), x_(i)).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5, 5);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> v(1 + trial % 9);
    for (double& x : v) x = u(rng);
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    const double f = std::uniform_real_distribution<double>(0, 1)(rng);
    const double n1 = static_cast<double>(v.size() - 1);
    double expected = sorted.back();
    for (std::size_t i = 0; i + 1 < sorted.size(); ++i) {
      const double f0 = static_cast<double>(i) / n1, f1 = static_cast<double>(i + 1) / n1;
      if (f >= f0 && f <= f1) {
        expected = sorted[i] + (f - f0) / (f1 - f0) * (sorted[i + 1] - sorted[i]);
        break;
      }
    }
    CHECK(percentile(v, f) == Approx(expected).margin(1e-12));
  }
}

TEST_CASE("boxStats: quartiles, Tukey whiskers and outliers", "[bench]") {
  const BoxStats b = boxStats({1, 2, 3, 4, 5, 6, 7, 8, 9, 100});
  CHECK(b.n == 10);
  CHECK(b.q1 == Approx(3.25));
  CHECK(b.median == Approx(5.5));
  CHECK(b.q3 == Approx(7.75));
  CHECK(b.whisker_low == 1);   // 1 ≥ 3.25 − 6.75
  CHECK(b.whisker_high == 9);  // 100 > 7.75 + 6.75
  REQUIRE(b.outliers.size() == 1);
  CHECK(b.outliers[0] == 100);
  CHECK(boxStats({kInfinity, kNaN}).n == 0);
}

TEST_CASE("summarizePlanner counts outcomes and censors unsolved runs", "[bench]") {
  std::vector<RunRecord> runs = {verifiedRun(0, "SST", 1, 0.5), verifiedRun(0, "SST", 2, 1.5),
                                 failedRun(0, "SST", 3, Outcome::NoSolution),
                                 failedRun(0, "RRT", 1, Outcome::Timeout)};
  runs.push_back(verifiedRun(0, "SST", 4, 1.0));
  runs.back().outcome = Outcome::VerificationFailed;  // solved and refined, not verified
  runs.back().verification_passed = false;
  runs.back().min_margin_refined = -3;
  const PlannerSummary s = summarizePlanner("SST", runs);
  CHECK(s.runs == 4);
  CHECK(s.solved == 3);
  CHECK(s.verified == 2);
  CHECK(s.time_median == Approx(1.25));  // {0.5, 1.0, 1.5, ∞}
  CHECK(std::isinf(s.time_p90));
  CHECK(s.kinodynamic_duration_median == Approx(11.0));
  CHECK(s.refined_duration_median == Approx(6.0));  // verified runs only: 5.5, 6.5
  CHECK(s.min_margin_refined == Approx(0.01));      // the failed verification is not counted
  CHECK(s.min_margin_kinodynamic == Approx(0.5));
  const PlannerSummary rrt = summarizePlanner("RRT", runs);
  CHECK(rrt.runs == 1);
  CHECK(rrt.solved == 0);
  CHECK(std::isinf(rrt.time_median));
  CHECK(std::isnan(rrt.refined_duration_median));
}

TEST_CASE("runProcesses: exit codes, output, timeouts", "[bench]") {
  std::map<std::size_t, ProcessResult> results;
  auto collect = [&](std::size_t i, const ProcessResult& r) { results[i] = r; };
  const std::vector<ProcessJob> jobs = {
      {{"/bin/sh", "-c", "echo out; echo err 1>&2; echo \"$BENCH_TEST_VALUE\"; exit 3"}, 10},
      {{"/bin/sh", "-c", "sleep 30"}, 0.3},
      {{"/nonexistent/program"}, 10},
      {{"/bin/sh", "-c", "kill -SEGV $$"}, 10},
  };
  runProcesses(jobs, 2, collect, {"BENCH_TEST_VALUE=from-parent"});
  REQUIRE(results.size() == 4);
  CHECK(results[0].started);
  CHECK(results[0].exit_code == 3);
  CHECK(results[0].out == "out\nfrom-parent\n");
  CHECK(results[0].err_tail == "err\n");
  CHECK_FALSE(results[0].timed_out);
  CHECK(results[1].timed_out);
  CHECK(results[1].signal == 9);
  CHECK_FALSE(results[2].started);
  CHECK_FALSE(results[2].error.empty());
  CHECK(results[3].signal == 11);
}

TEST_CASE("runProcesses: at most N jobs at once, and N together", "[bench]") {
  // Explicit synchronisation, no polling window: a job waits for a marker file with no limit but
  // its own kill, so how fast the machine is decides nothing.
  const fs::path dir =
      fs::temp_directory_path() / ("omniplan_run_processes_" + std::to_string(::getpid()));
  auto job = [&](const std::string& script, std::vector<std::string> arguments, double timeout) {
    std::vector<std::string> argv = {"/bin/sh", "-c", script, "sh", dir.string()};
    argv.insert(argv.end(), arguments.begin(), arguments.end());
    return ProcessJob{argv, timeout};
  };
  auto runAll = [&](const std::vector<ProcessJob>& jobs, int parallel) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::map<std::size_t, ProcessResult> results;
    runProcesses(jobs, parallel, [&](std::size_t i, const ProcessResult& r) { results[i] = r; });
    fs::remove_all(dir);
    REQUIRE(results.size() == jobs.size());
    return results;
  };

  SECTION("one at a time: the second job starts after the first has ended") {
    // The first waits for the second's marker: only its kill ends it when the runner is serial;
    // a runner that started both would let it see the marker and exit 0.
    const std::string first =
        "echo $$ > $1/first.tmp && mv $1/first.tmp $1/first; "
        "while [ ! -e $1/second ]; do sleep 0.01; done; echo met";
    const std::string second =
        "touch $1/second; while [ ! -e $1/first ]; do sleep 0.01; done; "
        "if kill -0 \"$(cat $1/first)\" 2>/dev/null; then echo overlapped; else echo after; fi";
    auto results = runAll({job(first, {}, 2), job(second, {}, 30)}, 1);
    CHECK(results[0].timed_out);
    CHECK(results[0].out.empty());
    CHECK(results[1].exit_code == 0);
    CHECK(results[1].out == "after\n");
  }
  SECTION("two at a time: each pair of jobs meets, and never three run") {
    // Jobs 2k and 2k+1 wait for each other's marker (a barrier): every job exits 0 only if its
    // partner ran beside it. Each counts the jobs running as it starts; of each pair the one that
    // starts second sees its partner, which cannot leave before the barrier.
    const std::string pair =
        "d=$1; i=$2; p=$3; touch $d/run.$i; set -- $d/run.*; echo $#; touch $d/seen.$i; "
        "while [ ! -e $d/seen.$p ]; do sleep 0.01; done; rm -f $d/run.$i";
    std::vector<ProcessJob> jobs;
    for (int i = 0; i < 4; ++i)
      jobs.push_back(job(pair, {std::to_string(i), std::to_string(i ^ 1)}, 30));
    int most_running = 0;
    for (const auto& [i, r] : runAll(jobs, 2)) {
      INFO("job " << i << ": " << r.out << r.err_tail);
      CHECK(r.exit_code == 0);
      CHECK_FALSE(r.timed_out);
      most_running = std::max(most_running, std::stoi(r.out.empty() ? "0" : r.out));
    }
    CHECK(most_running == 2);
  }
}

TEST_CASE("recordFromProcess: every failure kind is recorded, none dropped", "[bench]") {
  const RunSpec spec{1, "RRT", 7};
  ProcessResult p;
  p.started = true;
  p.wall_time = 4;
  p.max_rss_mb = 50;

  SECTION("timeout") {
    p.timed_out = true;
    p.signal = 9;
    const RunRecord r = recordFromProcess(spec, p, 2);
    CHECK(r.outcome == Outcome::Timeout);
    CHECK_FALSE(r.solved);
    CHECK(r.message == "killed by the watchdog after 4 s (time limit 2 s)");
    CHECK(r.memory_mb == 50);
  }
  SECTION("crash") {
    p.signal = 11;
    p.err_tail = "something\nlast words\n";
    const RunRecord r = recordFromProcess(spec, p, 2);
    CHECK(r.outcome == Outcome::Crashed);
    CHECK(plannerStatusNames().at(r.planner_status) == "Crash");
    CHECK(r.message.find("last words") != std::string::npos);
  }
  SECTION("error exit without a summary") {
    p.exit_code = 1;
    p.err_tail = "omniplan: map.goal.x: outside the bounds\n";
    const RunRecord r = recordFromProcess(spec, p, 2);
    CHECK(r.outcome == Outcome::Error);
    CHECK(r.message == "exit 1: omniplan: map.goal.x: outside the bounds");
  }
  SECTION("exit 0 with garbage") {
    p.exit_code = 0;
    p.out = "not json";
    CHECK(recordFromProcess(spec, p, 2).outcome == Outcome::InvalidOutput);
  }
  SECTION("a success claim without its numbers is invalid") {
    p.exit_code = 0;
    p.out = R"({"planner": {"solved": true, "first_solution_time": 1.0}})";
    const RunRecord r = recordFromProcess(spec, p, 2);
    CHECK(r.outcome == Outcome::InvalidOutput);
    CHECK_FALSE(r.solved);
  }
  SECTION("not program start") {
    p.started = false;
    p.error = "cannot run x";
    const RunRecord r = recordFromProcess(spec, p, 2);
    CHECK(r.outcome == Outcome::Error);
    CHECK(r.message == "cannot run x");
  }
}

namespace {

// A run's result as planTrajectory returns it, small and made by hand; its summary is what
// `omniplan plan --json` prints for it (toJson, beside readPlanSummary in omniplan::planner).
PlanResult planResult() {
  PlanResult r;
  r.map_name = "m";
  r.search.status = KinodynamicStatus::kSolved;
  r.search.planner = "SST";
  r.search.planning_time = 2.5;
  r.search.iterations = 1000;
  r.search.first_solution_time = 0.75;
  r.search.path_length = 6.25;
  r.search.segments = 40;
  r.search.trajectory.t = {0, 12.5};
  r.search_verification.emplace();
  r.search_verification->passed = true;
  r.search_verification->min_reaction_margin = 0.125;
  RefinementResult& refined = r.refinement.emplace();
  refined.status = RefinementStatus::kVerified;
  refined.ipopt_status = "Solve_Succeeded";
  refined.solve_time = 4.5;
  refined.iterations = 80;
  refined.mesh_rounds = 1;
  refined.verification.passed = true;
  refined.verification.min_reaction_margin = 0.0625;
  refined.trajectory.t = {0, 6.5};
  refined.trajectory.stage = "refined";
  r.trajectory = refined.trajectory;
  r.verification = refined.verification;
  r.status = PlanStatus::kVerified;
  return r;
}

nlohmann::json planSummary(const PlanResult& result = planResult()) {
  PlanOptions options;
  options.seed = 3;
  options.time_limit = 10;
  return toJson(result, options, PlanOutputs{"run0.json", ""});
}

RunRecord recordOf(const nlohmann::json& summary, int exit_code, const std::string& err = "") {
  ProcessResult p;
  p.started = true;
  p.exit_code = exit_code;
  p.out = summary.dump(2) + "\n";
  p.err_tail = err;
  return recordFromProcess(RunSpec{0, "SST", 3}, p, 10);
}

}  // namespace

TEST_CASE("recordFromProcess takes every field the log needs from plan --json", "[bench]") {
  SECTION("verified") {
    const RunRecord r = recordOf(planSummary(), 0);
    CHECK(r.outcome == Outcome::Verified);
    CHECK(r.solved);
    CHECK_FALSE(r.approximate);
    CHECK(plannerStatusNames().at(r.planner_status) == "Exact solution");
    CHECK(r.time == 0.75);  // first solution, not the whole search
    CHECK(r.kinodynamic_duration == 12.5);
    CHECK(r.solution_length == 6.25);
    CHECK(r.solution_segments == 40);
    CHECK(r.min_margin_kinodynamic == 0.125);
    CHECK(r.refined_duration == 6.5);
    CHECK(r.refinement_time == 4.5);
    CHECK(r.ipopt_status == "Solve_Succeeded");
    CHECK(r.min_margin_refined == 0.0625);
    CHECK(r.verification_passed);
    CHECK(r.message.empty());
  }
  SECTION("no solution: exit 3, the search time, nothing refined") {
    PlanResult none;
    none.search.planner = "SST";
    none.search.approximate = true;
    none.search.iterations = 9;
    none.search.planning_time = 10.25;
    none.search.stopped_by_time_limit = true;
    const RunRecord r = recordOf(planSummary(none), 3, "omniplan plan: no solution within 10 s\n");
    CHECK(r.outcome == Outcome::NoSolution);
    CHECK(r.solved);  // as OMPL counts an approximate solution
    CHECK(r.approximate);
    CHECK(r.time == 10.25);
    CHECK(std::isnan(r.kinodynamic_duration));
    CHECK(r.ipopt_status == "not run");
    CHECK(r.message == "no solution: omniplan plan: no solution within 10 s");
  }
  SECTION("the planner's trajectory failed verification: not refined, verification failed") {
    PlanResult failed = planResult();
    failed.search_verification->passed = false;
    failed.refinement.reset();
    failed.trajectory = failed.search.trajectory;
    failed.verification = *failed.search_verification;
    failed.status = PlanStatus::kVerificationFailed;
    const RunRecord r =
        recordOf(planSummary(failed), 4, "omniplan plan: the trajectory failed verification\n");
    CHECK(r.outcome == Outcome::VerificationFailed);
    CHECK_FALSE(r.verification_passed);
    CHECK(r.kinodynamic_duration == 12.5);
    CHECK(r.message.find("failed verification") != std::string::npos);
  }
  SECTION("the refinement failed: its status and reason, no refined numbers") {
    PlanResult kept = planResult();
    kept.refinement->status = RefinementStatus::kIterationLimit;
    kept.refinement->ipopt_status = "Maximum_Iterations_Exceeded";
    kept.refinement->message = "Ipopt failed: Maximum_Iterations_Exceeded";
    kept.refinement->solve_time = 7.5;
    kept.refinement->verification.passed = false;
    kept.trajectory = kept.search.trajectory;
    kept.verification = *kept.search_verification;
    const RunRecord r = recordOf(planSummary(kept), 0);
    CHECK(r.outcome == Outcome::RefinementFailed);
    CHECK(r.ipopt_status == "Maximum_Iterations_Exceeded");
    CHECK(r.refinement_time == 7.5);
    CHECK(std::isnan(r.refined_duration));
    CHECK(std::isnan(r.min_margin_refined));
    CHECK(r.message == "refinement failed: Ipopt failed: Maximum_Iterations_Exceeded");
  }
  SECTION("plan --no-refine: not refined, not a failed refinement (issue 12 finding 11)") {
    PlanResult unrefined = planResult();
    unrefined.refinement.reset();
    unrefined.trajectory = unrefined.search.trajectory;
    unrefined.verification = *unrefined.search_verification;
    const RunRecord r = recordOf(planSummary(unrefined), 0);
    CHECK(r.outcome == Outcome::NotRefined);
    CHECK(outcomeName(r.outcome) == "not refined");
    CHECK(r.message == "not refined");
    CHECK(r.kinodynamic_duration == 12.5);
    CHECK(r.ipopt_status == "not run");
    CHECK(std::isnan(r.refined_duration));
    CHECK_FALSE(r.verification_passed);
  }
  SECTION("a wrong type is invalid output, with nothing half-read") {
    nlohmann::json j = planSummary();
    j["refinement"]["duration"] = "6.5";
    const RunRecord r = recordOf(j, 0);
    CHECK(r.outcome == Outcome::InvalidOutput);
    CHECK(std::isnan(r.kinodynamic_duration));
    CHECK(r.message.find("duration") != std::string::npos);
  }
}

TEST_CASE("validate takes planner names as plan does, and names --planners", "[bench]") {
  BenchmarkOptions options;
  options.maps = {"m.json"};
  options.planners = {"sst", "Kpiece1", "PDST"};
  CHECK_NOTHROW(validate(options));
  options.planners = {"SST", "RRTstar"};
  try {
    validate(options);
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) ==
          "planners: unknown planner 'RRTstar' (SST, RRT, KPIECE1, EST, PDST)");
  }
  options.planners = {"SST", "sst"};
  CHECK_THROWS_WITH(validate(options), "planners: 'sst' given twice");
}

TEST_CASE("planCommand: summary on stdout, no report, no progress, the plan arguments last",
          "[bench]") {
  BenchmarkOptions options;
  options.time_limit = 2.5;
  options.plan_arguments = {"--nodes", "50"};
  const auto argv =
      planCommand("/bin/omniplan", "/maps/a.json", RunSpec{0, "RRT", 7}, options, "/tmp/run0.json");
  REQUIRE(argv.size() >= 4);
  CHECK(argv[0] == "/bin/omniplan");
  CHECK(argv[1] == "plan");
  CHECK(argv[2] == "/maps/a.json");
  auto valueOf = [&](const std::string& option) {
    const auto it = std::find(argv.begin(), argv.end(), option);
    REQUIRE(it != argv.end());
    REQUIRE(it + 1 != argv.end());
    return *(it + 1);
  };
  CHECK(valueOf("--planner") == "RRT");
  CHECK(valueOf("--seed") == "7");
  CHECK(std::stod(valueOf("--time-limit")) == 2.5);
  CHECK(valueOf("--out") == "/tmp/run0.json");
  CHECK(valueOf("--report").empty());
  CHECK(std::count(argv.begin(), argv.end(), "--json") == 1);
  CHECK(std::count(argv.begin(), argv.end(), "--quiet") == 1);
  CHECK(argv[argv.size() - 2] == "--nodes");
  CHECK(argv.back() == "50");
}

TEST_CASE("progress text and durations", "[bench]") {
  CHECK(formatDuration(45.2) == "45s");
  CHECK(formatDuration(187) == "3m07s");
  CHECK(formatDuration(3720) == "1h02m");
  CHECK(formatDuration(kNaN) == "?");
  CHECK(progressText(5, 10, 10, 10) == "[#####.....] 5/10  elapsed 10s  left ~10s");
  CHECK(progressText(0, 10, 1, 4) == "[....] 0/10  elapsed 1s  left ~?");
  CHECK(progressText(10, 10, 70, 4) == "[####] 10/10  elapsed 1m10s  left ~0s");
}

TEST_CASE("the logs' command lists up to kListedMaps maps, else their count", "[bench]") {
  std::vector<std::string> maps = {"a.json", "b.json", "c.json", "d.json"};
  CHECK(commandLineForLog(maps, "--runs 2") ==
        "omniplan bench a.json b.json c.json d.json --runs 2");
  maps.push_back("e.json");
  CHECK(commandLineForLog(maps, "--runs 2") == "omniplan bench MAP... (5 maps) --runs 2");
  CHECK(commandLineForLog({"a.json"}, "") == "omniplan bench a.json");
}
