// `omniplan generate` and `omniplan bench --json` end to end: a generated set benchmarked with
// real runs, the summary per family from the run and from its merged logs.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "test_support/run_cli.hpp"

namespace fs = std::filesystem;
using omniplan::test::readText;
using omniplan::test::runCli;
using omniplan::test::temporaryPath;

namespace {

struct TempDir {
  fs::path path = temporaryPath("generate_cli", "");
  TempDir() { fs::create_directories(path); }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

nlohmann::json parsed(const omniplan::test::CliResult& r) {
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  return nlohmann::json::parse(r.out);
}

}  // namespace

TEST_CASE("generate --json lists the set, bench --json summarises it per family, merged too",
          "[bench][cli][generate]") {
  TempDir dir;
  const std::string set = (dir.path / "set").string();
  const auto generated =
      parsed(runCli("generate cylinders --count 2 --seed 3 --out '" + set + "' --json"));
  REQUIRE(generated["maps"].size() == 2);
  CHECK(generated["family"] == "cylinders");
  const std::string first = generated["maps"][0]["file"];
  CHECK(fs::path(first).filename() == "cylinders_001.json");
  const std::string bytes = readText(first);
  // The same command again: the same files.
  parsed(runCli("generate cylinders --count 2 --seed 3 --out '" + set + "' --json"));
  CHECK(readText(first) == bytes);

  const std::string out = (dir.path / "r.log").string();
  const auto bench = parsed(runCli("bench '" + set + "/cylinders_001.json' '" + set +
                                   "/cylinders_002.json' --planners SST --runs 1 "
                                   "--time-limit 5 --jobs 2 --json --out '" +
                                   out + "' --plan-args '--geometric-routes 0'"));
  REQUIRE(bench["families"].size() == 1);
  const auto& family = bench["families"][0];
  CHECK(family["family"] == "cylinders");
  CHECK(family["maps"] == 2);
  CHECK(family["runs"] == 2);
  CHECK(bench["maps"].size() == 2);
  CHECK(bench["maps"][0]["family"] == "cylinders");
  CHECK(fs::exists(dir.path / "r.summary.svg"));
  // Verified runs have a time to the verified trajectory and a duration ratio ≥ 1.
  if (family["verified"] == 2) {
    CHECK(family["verified_time_median"].get<double>() > 0);
    CHECK(family["relative_duration_median"].get<double>() == 1.0);  // one run per map: the best
  }

  const auto merged =
      parsed(runCli("bench --merge '" + (dir.path / "r.cylinders_001.log").string() + "' '" +
                    (dir.path / "r.cylinders_002.log").string() + "' --json --out '" +
                    (dir.path / "m.log").string() + "'"));
  CHECK(merged["families"] == bench["families"]);
  CHECK(merged["runs"] == 2);
}

TEST_CASE("generate: bad arguments are one line naming the option, and write nothing",
          "[bench][cli][generate]") {
  TempDir dir;
  const std::string file = (dir.path / "a_file").string();
  std::ofstream(file) << "x";
  const std::string out = " --out '" + (dir.path / "set").string() + "'";
  struct Case {
    std::string arguments, prefix;
  };
  for (const Case& c : {Case{"caves" + out, "omniplan: FAMILY: unknown family 'caves'"},
                        Case{"boxes --count 0" + out, "omniplan: --count: "},
                        Case{"boxes --clearance 2" + out, "omniplan: --clearance: "},
                        Case{"rooms --out '" + file + "'", "omniplan: --out: "},
                        Case{"cylinders --clearance 1 --max-attempts 2" + out,
                             "omniplan: --count: map 1 (cylinders_001): no candidate of 2"}}) {
    const auto r = runCli("generate " + c.arguments);
    INFO(c.arguments << "\n" << r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.rfind(c.prefix, 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK((!fs::exists(dir.path / "set") || fs::is_empty(dir.path / "set")));
  }
}
