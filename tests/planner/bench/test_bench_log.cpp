// The benchmark's OMPL log: as ompl_benchmark_statistics loads it into SQLite, read back and
// merged, and the Markdown table and boxplots made from its runs.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "omniplan/bench/bench.hpp"
#include "omniplan/dynamics/error.hpp"
#include "planner/bench/bench_test_runs.hpp"
#include "test_support/run_cli.hpp"

namespace fs = std::filesystem;
using namespace omniplan;
using namespace omniplan::bench;
using namespace omniplan::bench::test_runs;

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
