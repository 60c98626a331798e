// `omniplan bench` end to end: real planner runs in subprocesses, the log loaded with OMPL's
// ompl_benchmark_statistics into SQLite and queried there.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_support/run_cli.hpp"

namespace fs = std::filesystem;
using omniplan::test::readText;
using omniplan::test::runCli;
using omniplan::test::temporaryPath;

namespace {

const std::string kData = OMNIPLAN_TEST_DATA_DIR;

std::string shell(const std::string& command) {
  const auto out = temporaryPath("bench_cli_sh", ".out");
  const int status = std::system((command + " >'" + out.string() + "' 2>&1").c_str());
  std::string text = readText(out);
  fs::remove(out);
  INFO(command << "\n" << text);
  REQUIRE(status == 0);
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text;
}

fs::path load(const std::string& logs, const fs::path& dir) {
  const fs::path db = dir / "r.db";
  shell("ompl_benchmark_statistics " + logs + " -d '" + db.string() + "'");
  return db;
}

std::string query(const fs::path& db, const std::string& sql) {
  return shell("sqlite3 '" + db.string() + "' \"" + sql + "\"");
}

struct TempDir {
  fs::path path = temporaryPath("bench_cli", "");
  TempDir() { fs::create_directories(path); }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

}  // namespace

// Real `omniplan plan` runs (planner, refinement, verification) on a tiny map.
TEST_CASE("bench: two planners, two seeds, two jobs, loaded into SQLite", "[bench][cli]") {
  TempDir dir;
  const auto r = runCli("bench '" + kData + "/bench_tiny.json' --planners SST,RRT --runs 2 " +
                        "--time-limit 2 --jobs 2 --out '" + (dir.path / "r.log").string() + "'");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  REQUIRE(fs::exists(dir.path / "r.log"));
  REQUIRE(fs::exists(dir.path / "r.bench_tiny.svg"));
  CHECK(readText(dir.path / "r.bench_tiny.svg").find("<svg") != std::string::npos);
  // The Markdown table, one row per planner, and the per-run lines on stderr (not a TTY).
  CHECK(r.out.find("### bench_tiny") != std::string::npos);
  CHECK(r.out.find("| SST | 2 |") != std::string::npos);
  CHECK(r.out.find("| RRT | 2 |") != std::string::npos);
  CHECK(r.err.find("4/4") != std::string::npos);

  const auto db = load("'" + (dir.path / "r.log").string() + "'", dir.path);
  CHECK(query(db, "select name from experiments") == "bench_tiny");
  CHECK(query(db, "select count(*) from plannerConfigs") == "2");
  CHECK(query(db, "select count(*) from runs") == "4");
  CHECK(query(db,
              "select group_concat(p.name || ':' || r.seed) from (select * from runs order by "
              "plannerid, seed) r join plannerConfigs p on p.id = r.plannerid") ==
        "control_SST:1,control_SST:2,control_RRT:1,control_RRT:2");
  // The extra columns are there, and every run has an outcome.
  const std::string columns = query(db, "select group_concat(name) from pragma_table_info('runs')");
  for (const char* c : {"refined_duration", "refinement_time", "ipopt_status",
                        "min_reaction_margin_kinodynamic", "min_reaction_margin_refined",
                        "verification_passed", "outcome", "status", "time", "solved"})
    CHECK(columns.find(c) != std::string::npos);
  CHECK(query(db, "select count(*) from runs where outcome is null") == "0");
  // The refinement ran: on this open map at least one run ends verified.
  CHECK(std::stoi(query(db,
                        "select count(*) from runs r join enums e on e.name = 'outcome' and "
                        "e.value = r.outcome where e.description = 'verified'")) >= 1);
  // A verified run carries the numbers that back it.
  CHECK(query(db,
              "select count(*) from runs r join enums e on e.name = 'outcome' and e.value = "
              "r.outcome where e.description = 'verified' and (r.refined_duration is null or "
              "r.min_reaction_margin_refined is null or r.verification_passed = 0 or "
              "r.solved = 0)") == "0");
}

TEST_CASE("bench: failed, killed and invalid runs are recorded, never dropped", "[bench][cli]") {
  TempDir dir;
  SECTION("a goal behind a wall: no solution") {
    const auto r = runCli("bench '" + kData + "/bench_walled_off.json' --planners RRT --runs 2 " +
                          "--time-limit 0.5 --out '" + (dir.path / "w.log").string() + "'");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    const auto db = load("'" + (dir.path / "w.log").string() + "'", dir.path);
    CHECK(query(db, "select count(*) from runs") == "2");
    // As OMPL logs it, "solved" counts RRT's approximate solution (the closest approach); the
    // run is no solution all the same: no exact one, nothing refined or verified.
    CHECK(query(db,
                "select group_concat(solved || approximate_solution || verification_passed || "
                "ifnull(refined_duration, 'NULL')) from runs") == "110NULL,110NULL");
    CHECK(query(db,
                "select group_concat(e.description) from runs r join enums e on e.name = "
                "'status' and e.value = r.status") == "Approximate solution,Approximate solution");
    CHECK(query(db,
                "select group_concat(e.description) from runs r join enums e on e.name = "
                "'outcome' and e.value = r.outcome") == "no solution,no solution");
    CHECK(r.out.find("| RRT | 2 | 0 | 0 | > 0.5 | > 0.5 |") != std::string::npos);
  }
  SECTION("the watchdog kills a run: timeout") {
    const auto r =
        runCli("bench '" + kData + "/bench_tiny.json' --planners SST --runs 1 " +
               "--time-limit 5 --watchdog 0.3 " +
               // a search that keeps improving until its 5 s limit, far past the watchdog
               "--plan-args '--improvement-iterations 100000000' --out '" +
               (dir.path / "t.log").string() + "'");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    const auto db = load("'" + (dir.path / "t.log").string() + "'", dir.path);
    CHECK(query(db,
                "select e.description, r.solved from runs r join enums e on e.name = 'outcome' "
                "and e.value = r.outcome") == "timeout|0");
    CHECK(r.err.find("watchdog") != std::string::npos);
  }
  SECTION("every run refuses its arguments: error, with plan's one line") {
    const auto r = runCli("bench '" + kData + "/bench_tiny.json' --planners SST,RRT --runs 1 " +
                          "--time-limit 1 --plan-args '--nodes 1' --out '" +
                          (dir.path / "e.log").string() + "'");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    const auto db = load("'" + (dir.path / "e.log").string() + "'", dir.path);
    CHECK(query(db,
                "select group_concat(e.description || '|' || r.solved || '|' || r.exit_code) "
                "from runs r join enums e on e.name = 'outcome' and e.value = r.outcome") ==
          "error|0|2,error|0|2");  // a bad option value is a usage error (exit 2)
    CHECK(r.err.find("--nodes: expected a whole number in [2, 10000], got '1'") !=
          std::string::npos);
    CHECK(r.out.find("| SST | 1 | 0 | 0 |") != std::string::npos);
  }
}

TEST_CASE("bench: shards are disjoint, load together, and merge into the whole", "[bench][cli]") {
  TempDir dir;
  const std::string common = "bench '" + kData + "/bench_walled_off.json' '" + kData +
                             "/bench_tiny.json' --planners RRT --runs 2 --time-limit 0.5 ";
  for (int i = 1; i <= 2; ++i) {
    const auto r = runCli(common + "--shard " + std::to_string(i) + "/2 --out '" +
                          (dir.path / ("s" + std::to_string(i) + ".log")).string() + "'");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
  }
  // Two maps: one log per map and shard.
  for (const char* f : {"s1.bench_tiny.log", "s1.bench_walled_off.log", "s2.bench_tiny.log",
                        "s2.bench_walled_off.log"})
    REQUIRE(fs::exists(dir.path / f));
  const std::string d = dir.path.string();
  const auto db = load("'" + d + "'/s1.*.log '" + d + "'/s2.*.log", dir.path);
  CHECK(query(db, "select count(*) from runs") == "4");  // 2 maps × 1 planner × 2 seeds
  CHECK(query(db,
              "select group_concat(x.name || ':' || r.seed || '@' || x.shard_index) from (select "
              "* from runs order by experimentid, seed) r join experiments x on x.id = "
              "r.experimentid where x.name = 'bench_tiny'") == "bench_tiny:1@1,bench_tiny:2@2");

  // `cat` of the shards, merged by omniplan, is one experiment per map with every run.
  std::ofstream(dir.path / "cat.log")
      << readText(dir.path / "s1.bench_tiny.log") << readText(dir.path / "s2.bench_tiny.log");
  const auto m = runCli("bench --merge '" + d + "/cat.log' --out '" + d + "/merged.log'");
  INFO(m.out << m.err);
  REQUIRE(m.exit_code == 0);
  const auto merged = load("'" + d + "/merged.log'", dir.path);
  CHECK(query(merged, "select count(*) from experiments") == "1");
  CHECK(query(merged, "select group_concat(seed) from (select seed from runs order by seed)") ==
        "1,2");
}

TEST_CASE("bench: bad arguments are one line and exit 1", "[bench][cli]") {
  TempDir dir;
  const std::string out = " --out '" + (dir.path / "x.log").string() + "'";
  struct Case {
    std::string arguments, prefix;
  };
  for (const Case& c :
       {Case{"'" + kData + "/bench_tiny.json' --shard 3/2", "omniplan: --shard: "},
        Case{"'" + kData + "/bench_tiny.json' --planners SST,FOO", "omniplan: --planners: "},
        Case{"'" + kData + "/bench_tiny.json' --runs 0", "omniplan: --runs: "},
        Case{"'" + kData + "/bench_tiny.json' --time-limit -1", "omniplan: --time-limit: "},
        Case{"'" + kData + "/no_such_map.json'", "omniplan: map"}}) {
    const auto r = runCli("bench " + c.arguments + out);
    INFO(c.arguments << "\n" << r.err);
    CHECK(r.exit_code == (c.prefix.rfind("omniplan: --", 0) == 0 ? 2 : 1));  // option or file
    CHECK(r.err.rfind(c.prefix, 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_FALSE(fs::exists(dir.path / "x.log"));
  }
}

TEST_CASE("bench --merge: the version line is exactly OMPL's, a stray byte before it is refused",
          "[bench][cli]") {
  TempDir dir;
  const std::string log =
      readText(std::string(OMNIPLAN_SOURCE_DIR) + "/benchmarks/results/results.corridor.log");
  REQUIRE(log.rfind("OMPL version 1.5.2\n", 0) == 0);
  const std::string out = " --out '" + (dir.path / "merged.log").string() + "'";
  const fs::path good = dir.path / "good.log";
  std::ofstream(good) << log;
  const auto merged = runCli("bench --merge '" + good.string() + "'" + out);
  INFO(merged.err);
  REQUIRE(merged.exit_code == 0);
  const fs::path bad = dir.path / "bad.log";
  for (const std::string stray : {"\x01", "x", " "}) {
    std::ofstream(bad) << stray << log;
    const auto r = runCli("bench --merge '" + bad.string() + "'" + out);
    INFO(int(stray[0]) << ": " << r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.err ==
          "omniplan: " + bad.string() + ":1: expected 'OMPL version <major.minor.patch>'\n");
  }
}
