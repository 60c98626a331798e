// The benchmark's parts: run slicing, statistics, the subprocess runner, the run record, and the
// OMPL log as ompl_benchmark_statistics loads it into SQLite.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include <unistd.h>

#include "omniplan/bench/bench.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/planner/plan_summary.hpp"
#include "test_support/run_cli.hpp"

namespace fs = std::filesystem;
using namespace omniplan;
using namespace omniplan::bench;

namespace {

std::string shell(const std::string& command) {
  const auto out = test::temporaryPath("bench_sh", ".out");
  const int status = std::system((command + " >'" + out.string() + "' 2>&1").c_str());
  std::string text = test::readText(out);
  fs::remove(out);
  INFO(command << "\n" << text);
  REQUIRE(status == 0);
  return text;
}

// Loads logs with OMPL's own tool and returns the database path.
fs::path loadIntoSqlite(const std::vector<fs::path>& logs) {
  const auto db = test::temporaryPath("bench", ".db");
  std::string command = "ompl_benchmark_statistics";
  for (const auto& log : logs) command += " '" + log.string() + "'";
  shell(command + " -d '" + db.string() + "'");
  return db;
}

std::string query(const fs::path& db, const std::string& sql) {
  std::string text = shell("sqlite3 '" + db.string() + "' \"" + sql + "\"");
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text;
}

RunRecord run(std::size_t map, const std::string& planner, unsigned long seed, Outcome outcome) {
  RunRecord r;
  r.map = map;
  r.planner = planner;
  r.seed = seed;
  r.outcome = outcome;
  return r;
}

RunRecord verifiedRun(std::size_t map, const std::string& planner, unsigned long seed, double t) {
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

RunRecord failedRun(std::size_t map, const std::string& planner, unsigned long seed, Outcome o) {
  RunRecord r = run(map, planner, seed, o);
  r.exit_code = o == Outcome::Timeout ? -1 : 3;
  return r;
}

LogHeader header(int runs) {
  LogHeader h;
  h.host = "testhost";
  h.start_time = "2024-01-01T00:00:00";
  h.cpu_info = "test CPU x 2";
  h.setup = "omniplan test\nline two";
  h.time_limit = 2;
  h.runs_per_planner = runs;
  h.total_time = 12.5;
  return h;
}

fs::path writeLog(const Experiment& e, const LogHeader& h) {
  const auto path = test::temporaryPath("bench", ".log");
  std::ofstream out(path);
  writeOmplLog(out, e, h);
  return path;
}

// Shard i of 2 of `full`, as `bench --shard i/2` would have logged it.
LoggedExperiment shard(const Experiment& full, const std::vector<RunSpec>& specs, int i) {
  LoggedExperiment x{full, header(3)};
  x.experiment.runs.clear();
  for (const auto& s : shardRuns(specs, {i, 2}))
    for (const auto& r : full.runs)
      if (r.planner == s.planner && r.seed == s.seed) x.experiment.runs.push_back(r);
  x.header.shard = {i, 2};
  return x;
}

}  // namespace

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

TEST_CASE("runProcesses: exit codes, output, timeouts, parallelism", "[bench]") {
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

  // Parallelism without a clock: each job marks itself running in a folder, counts the marks,
  // then waits for a sibling to be running too (or, alone, gives up after ~2 s).
  const std::string dir =
      (fs::temp_directory_path() / ("omniplan_run_processes_" + std::to_string(::getpid())))
          .string();
  // Counting with the shell's own glob (no ls | wc per poll), so that polling stays cheap on a
  // loaded machine.
  const std::string job_script = "d=" + dir + "; mkdir -p $d; touch $d/$$; set -- $d/*; echo $#; " +
                                 "i=0; while [ $# -lt 2 ] && [ $i -lt 50 ]; do sleep 0.04; " +
                                 "i=$((i+1)); set -- $d/*; done; echo $#; rm -f $d/$$";
  auto run = [&](int parallel, std::size_t count) {
    std::vector<int> most_running;  // per job: the most marks it saw
    const std::vector<ProcessJob> jobs(count, ProcessJob{{"/bin/sh", "-c", job_script}, 30});
    runProcesses(jobs, parallel, [&](std::size_t, const ProcessResult& r) {
      CHECK(r.exit_code == 0);
      int a = 0, b = 0;
      std::istringstream(r.out) >> a >> b;
      most_running.push_back(std::max(a, b));
    });
    fs::remove_all(dir);
    REQUIRE(most_running.size() == count);
    return *std::max_element(most_running.begin(), most_running.end());
  };
  CHECK(run(1, 2) == 1);  // one at a time: a job never sees a sibling
  CHECK(run(2, 4) == 2);  // two at a time: the jobs meet, and never three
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

TEST_CASE("every outcome is a row of the log, never dropped", "[bench]") {
  Experiment e;
  e.name = "all_outcomes";
  e.planners = {"SST"};
  for (std::size_t k = 0; k < outcomeNames().size(); ++k) {
    const auto o = static_cast<Outcome>(k);
    e.runs.push_back(o == Outcome::Verified ? verifiedRun(0, "SST", k + 1, 0.5)
                                            : failedRun(0, "SST", k + 1, o));
  }
  const auto log = writeLog(e, header(static_cast<int>(e.runs.size())));
  const auto db = loadIntoSqlite({log});
  std::string expected;
  for (std::size_t k = 0; k < outcomeNames().size(); ++k)
    expected += (k ? "," : "") + std::to_string(k + 1) + ":" + outcomeNames()[k];
  CHECK(query(db,
              "select group_concat(r.seed || ':' || o.description) from (select * from runs "
              "order by seed) r join enums o on o.name = 'outcome' and o.value = r.outcome") ==
        expected);
  CHECK(query(db, "select count(*) from runs where solved = 1") == "1");
  // Read back, every run is there with its outcome.
  std::ifstream in(log);
  const auto back = readOmplLog(in, log.string());
  REQUIRE(back.size() == 1);
  REQUIRE(back[0].experiment.runs.size() == e.runs.size());
  for (std::size_t k = 0; k < e.runs.size(); ++k)
    CHECK(back[0].experiment.runs[k].outcome == e.runs[k].outcome);
  fs::remove(log);
  fs::remove(db);
}

TEST_CASE("ipopt status names map to the log's enum", "[bench]") {
  const auto& names = ipoptStatusNames();
  CHECK(names.at(ipoptStatusIndex("Solve_Succeeded")) == "Solve_Succeeded");
  CHECK(names.at(ipoptStatusIndex("solve_succeeded")) == "Solve_Succeeded");
  CHECK(names.at(ipoptStatusIndex("SUCCESS")) == "Solve_Succeeded");
  CHECK(names.at(ipoptStatusIndex("MAXITER_EXCEEDED")) == "Maximum_Iterations_Exceeded");
  CHECK(names.at(ipoptStatusIndex("not run")) == "not run");
  CHECK(names.at(ipoptStatusIndex("something else")) == "other");
  CHECK(plannerStatusNames().size() == 9);
  CHECK(plannerStatusNames().at(6) == "Exact solution");
}

TEST_CASE("the OMPL log loads with ompl_benchmark_statistics, failures included", "[bench]") {
  Experiment e;
  e.name = "tiny_map";
  e.map_file = "/maps/tiny map.json";
  e.planners = {"SST", "RRT"};
  e.runs = {verifiedRun(0, "SST", 1, 0.25), verifiedRun(0, "SST", 2, 0.75),
            failedRun(0, "RRT", 1, Outcome::Timeout), failedRun(0, "RRT", 2, Outcome::Crashed)};
  e.runs[1].ipopt_status = "Maximum_CpuTime_Exceeded";
  const auto log = writeLog(e, header(2));
  const auto db = loadIntoSqlite({log});

  CHECK(query(db, "select count(*) from experiments") == "1");
  CHECK(query(db, "select name, timelimit, runcount, hostname, totaltime from experiments") ==
        "tiny_map|2.0|2|testhost|12.5");
  CHECK(query(db, "select map_file, shard_index, shard_count from experiments") ==
        "/maps/tiny map.json|1|1");
  CHECK(query(db, "select group_concat(name) from (select name from plannerConfigs order by id)") ==
        "control_SST,control_RRT");
  CHECK(query(db, "select count(*) from runs") == "4");
  // Every extra field is a column, with NULL where a run has no value.
  CHECK(query(db,
              "select seed, time, solved, refined_duration, refinement_time, "
              "min_reaction_margin_kinodynamic, min_reaction_margin_refined, "
              "verification_passed from runs join plannerConfigs p on p.id = plannerid "
              "where p.name = 'control_SST' order by seed") ==
        "1|0.25|1|5.25|1.5|0.5|0.01|1\n2|0.75|1|5.75|1.5|0.5|0.02|1");
  CHECK(query(db,
              "select e.description from runs r join enums e on e.name = 'ipopt_status' and "
              "e.value = r.ipopt_status order by r.id") ==
        "Solve_Succeeded\nMaximum_CpuTime_Exceeded\nnot run\nnot run");
  CHECK(query(db,
              "select o.description, r.solved, r.verification_passed, "
              "ifnull(r.refined_duration, 'NULL') from runs r join plannerConfigs p on p.id = "
              "r.plannerid join enums o on o.name = 'outcome' and o.value = r.outcome where "
              "p.name = 'control_RRT' order by r.seed") == "timeout|0|0|NULL\ncrashed|0|0|NULL");
  fs::remove(log);
  fs::remove(db);
}

TEST_CASE("shard logs load together into one database", "[bench]") {
  Experiment full;
  full.name = "m";
  full.planners = {"SST", "RRT"};
  const auto specs = enumerateRuns(1, full.planners, 3);
  for (const auto& s : specs) full.runs.push_back(verifiedRun(0, s.planner, s.seed, 0.1 * s.seed));
  std::vector<fs::path> logs;
  for (int i = 1; i <= 2; ++i) {
    const auto [part, h] = shard(full, specs, i);
    logs.push_back(writeLog(part, h));
  }
  const auto db = loadIntoSqlite(logs);
  CHECK(query(db, "select count(*) from experiments") == "2");
  CHECK(query(db, "select count(*) from plannerConfigs") == "2");  // same planner settings
  CHECK(query(db, "select count(*) from runs") == "6");
  CHECK(query(db,
              "select group_concat(p.name || ':' || r.seed) from (select * from runs order by "
              "plannerid, seed) r join plannerConfigs p on p.id = r.plannerid") ==
        "control_SST:1,control_SST:2,control_SST:3,control_RRT:1,control_RRT:2,control_RRT:3");
  for (const auto& l : logs) fs::remove(l);
  fs::remove(db);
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

TEST_CASE("Markdown table and SVG boxplots show what the runs say", "[bench]") {
  Experiment e;
  e.name = "corridor";
  e.map_file = "maps/corridor.json";
  e.planners = {"SST", "RRT"};
  for (unsigned long s = 1; s <= 4; ++s) e.runs.push_back(verifiedRun(0, "SST", s, 0.5 * s));
  e.runs.push_back(failedRun(0, "RRT", 1, Outcome::NoSolution));
  const std::string md = markdownTable(e, 10);
  CHECK(md.find("### corridor (maps/corridor.json)") != std::string::npos);
  // SST: times 0.5..2 → median 1.25, p90 1.85; refined durations 5.5..7 → median 6.25.
  CHECK(md.find("| SST | 4 | 4 | 4 | 1.25 | 1.85 | 11.2 | 6.25 | 1.5 | 0.5 | 0.01 |") !=
        std::string::npos);
  CHECK(md.find("| RRT | 1 | 0 | 0 | > 10 | > 10 | – | – | – | – | – |") != std::string::npos);

  CHECK(md.find("Outcomes: SST: 4 verified; RRT: 1 no solution.") != std::string::npos);

  const std::string svg = boxplotSvg(e, 10);
  CHECK(svg.find("<svg") != std::string::npos);
  CHECK(svg.find("</svg>") != std::string::npos);
  auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (std::size_t p = 0; (p = svg.find(what, p)) != std::string::npos; ++p) ++n;
    return n;
  };
  CHECK(count("class=\"box\"") == 2);  // SST in both panels; RRT has no data
  CHECK(count("no data") == 2);
  CHECK(count("4/4 solved") == 1);
  CHECK(count("0/1 verified") == 1);
}

TEST_CASE("logs read back: round trip, concatenated shards merge, bad logs say where", "[bench]") {
  Experiment full;
  full.name = "m";
  full.map_file = "maps/m.json";
  full.planners = {"SST", "RRT"};
  const auto specs = enumerateRuns(1, full.planners, 3);
  for (const auto& s : specs) full.runs.push_back(verifiedRun(0, s.planner, s.seed, 0.1 * s.seed));
  full.runs[1] = failedRun(0, "SST", 2, Outcome::Timeout);
  full.runs[1].memory_mb = 12.5;
  full.runs[4].ipopt_status = "Restoration_Failed";
  full.runs[4].outcome = Outcome::RefinementFailed;

  std::ostringstream one;
  writeOmplLog(one, full, header(3));
  std::istringstream in_one(one.str());
  const auto back = readOmplLog(in_one, "one.log");
  REQUIRE(back.size() == 1);
  CHECK(back[0].experiment.name == "m");
  CHECK(back[0].experiment.map_file == "maps/m.json");
  CHECK(back[0].experiment.planners == full.planners);
  CHECK(back[0].header.time_limit == 2);
  CHECK(back[0].header.runs_per_planner == 3);
  CHECK(back[0].header.host == "testhost");
  CHECK(back[0].header.setup == "omniplan test\nline two\n");
  REQUIRE(back[0].experiment.runs.size() == full.runs.size());
  // Written again, it is the same log: every field survived.
  std::ostringstream again;
  writeOmplLog(again, back[0].experiment, back[0].header);
  CHECK(again.str() == one.str());

  // Shards concatenated into one stream (as `cat shard*.log` makes) merge into the whole.
  std::ostringstream cat;
  for (int i = 1; i <= 2; ++i) {
    const auto [part, h] = shard(full, specs, i);
    writeOmplLog(cat, part, h);
  }
  std::istringstream in_cat(cat.str());
  const auto parts = readOmplLog(in_cat, "cat.log");
  REQUIRE(parts.size() == 2);
  const auto merged = mergeExperiments(parts);
  REQUIRE(merged.size() == 1);
  CHECK(merged[0].header.total_time == Approx(25.0));
  std::ostringstream merged_log;
  writeOmplLog(merged_log, merged[0].experiment, merged[0].header);
  LogHeader whole = header(3);
  whole.total_time = 25;
  std::ostringstream expected;
  writeOmplLog(expected, full, whole);
  CHECK(merged_log.str() == expected.str());

  // The same run twice is an error, not a silent double count.
  CHECK_THROWS_AS(mergeExperiments({back[0], back[0]}), InputError);
  // A broken log names the file and line.
  std::string broken = one.str();
  broken.replace(broken.find("3 runs"), 6, "x runs");
  std::istringstream in_broken(broken);
  try {
    readOmplLog(in_broken, "broken.log");
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).rfind("broken.log:", 0) == 0);
  }
}

TEST_CASE("a log's counts are whole numbers in range, never cast from 1e90 (fuzz_bench_log)",
          "[bench]") {
  // libFuzzer (UBSan) found "1.22222e+90 runs" cast to int; every count is now checked first.
  const std::string log = omniplan::test::readText(std::string(OMNIPLAN_SOURCE_DIR) +
                                                   "/benchmarks/results/results.corridor.log");
  REQUIRE(log.find("\n10 runs\n") != std::string::npos);
  for (const std::string count : {"1.22222e+90", "-1", "2.5"}) {
    std::string broken = log;
    broken.replace(broken.find("\n10 runs\n") + 1, 2, count);
    std::istringstream in(broken);
    INFO(count);
    CHECK_THROWS_WITH(readOmplLog(in, "fuzz.log"),
                      Catch::StartsWith("fuzz.log:") && Catch::Contains("whole number of runs"));
  }
  // An experiment property without a name (" = x") was vector::at(0) on no tokens.
  std::string unnamed = log;
  const std::size_t property = unnamed.find("\nmap_file ");
  REQUIRE(property != std::string::npos);
  unnamed.replace(property + 1, unnamed.find(" = ", property) - property - 1, "");
  std::istringstream in(unnamed);
  CHECK_THROWS_WITH(readOmplLog(in, "fuzz.log"), Catch::Contains("expected '<name> <TYPE>"));
}
