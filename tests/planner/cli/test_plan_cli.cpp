// `omniplan plan` as a user runs it: determinism across processes (byte-for-byte files), the
// no-solution exit, bad maps and options, and the trajectory file it writes.
#include <sys/wait.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "omniplan/core/map_io.hpp"
#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/core/verify.hpp"
#include "test_support/run_cli.hpp"

namespace fs = std::filesystem;
using namespace omniplan;
using omniplan::test::CliResult;
using omniplan::test::readText;

namespace {

CliResult plan(const std::string& arguments) {
  return omniplan::test::runCli("plan " + arguments);
}

fs::path scratch(const std::string& name) {
  return omniplan::test::temporaryPath("omniplan_plan_cli_" + name, ".out");
}

std::string dataFile(const std::string& name) {
  return std::string(OMNIPLAN_TEST_DATA_DIR) + "/" + name;
}

// The file without the one field that is allowed to differ between runs (wall-clock time).
nlohmann::json withoutTimes(nlohmann::json j) {
  j.erase("planning_time");
  return j;
}

}  // namespace

TEST_CASE("plan: same seed in two processes, the same trajectory file", "[plan][cli]") {
  const fs::path a = scratch("a.json"), b = scratch("b.json"), c = scratch("c.json");
  const std::string map = "'" + dataFile("kinodynamic/tiny.json") + "'";
  const std::string common = " --seed 4 --time-limit 120 --no-refine --report '' --quiet --out ";
  const CliResult first = plan(map + common + "'" + a.string() + "'");
  INFO(first.err);
  REQUIRE(first.exit_code == 0);
  REQUIRE(plan(map + common + "'" + b.string() + "'").exit_code == 0);
  const nlohmann::json ja = nlohmann::json::parse(readText(a)),
                       jb = nlohmann::json::parse(readText(b));
  CHECK(withoutTimes(ja) == withoutTimes(jb));
  CHECK(ja.at("stage") == "kinodynamic");
  CHECK(ja.at("seed") == 4);
  // Another seed, another trajectory.
  REQUIRE(plan(map + " --seed 5 --no-refine --report '' --quiet --out '" + c.string() + "'")
              .exit_code == 0);
  CHECK(nlohmann::json::parse(readText(c)).at("controls") != ja.at("controls"));
}

TEST_CASE("plan: same seed in two processes, the same refined trajectory", "[plan][cli]") {
  const fs::path a = scratch("refined_a.json"), b = scratch("refined_b.json");
  const std::string map = "'" + dataFile("kinodynamic/tiny.json") + "'";
  const std::string common = " --seed 3 --nodes 30 --report '' --quiet --out ";
  REQUIRE(plan(map + common + "'" + a.string() + "'").exit_code == 0);
  REQUIRE(plan(map + common + "'" + b.string() + "'").exit_code == 0);
  nlohmann::json ja = withoutTimes(nlohmann::json::parse(readText(a))),
                 jb = withoutTimes(nlohmann::json::parse(readText(b)));
  REQUIRE(ja.at("stage") == "refined");
  for (nlohmann::json* j : {&ja, &jb}) (*j)["verification"]["refinement"].erase("refine_time");
  CHECK(ja == jb);
}

TEST_CASE("plan: the trajectory file round-trips and re-verifies", "[plan][cli]") {
  const fs::path out = scratch("roundtrip.json"), report = scratch("roundtrip.svg");
  const CliResult r =
      plan("'" + dataFile("kinodynamic/tiny.json") + "' --seed 1 --no-refine --quiet" + " --out '" +
           out.string() + "' --report '" + report.string() + "' --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  CHECK(summary.at("planner").at("solved") == true);
  CHECK(summary.at("verification").at("passed") == true);
  CHECK(summary.at("refinement").at("ran") == false);
  CHECK(readText(report).find("<svg") != std::string::npos);

  const Trajectory back = readTrajectoryFile(out.string());
  CHECK(trajectoryToJson(back) == nlohmann::json::parse(readText(out)));
  CHECK(back.stage == "kinodynamic");
  CHECK(back.control_interpolation == ControlInterpolation::ZeroOrderHold);
  // What was read back still passes the dense replay, with the figures the file stores.
  const Map map = loadMap(dataFile("kinodynamic/tiny.json"));
  const VerificationReport again = verifyTrajectory(map, back);
  CHECK(again.passed);
  CHECK(again.min_reaction_margin ==
        Approx(back.verification.at("min_reaction_margin").get<double>()).margin(1e-9));
}

TEST_CASE("plan: refinement is on by default", "[plan][cli]") {
  const fs::path out = scratch("refined.json");
  const CliResult r =
      plan("'" + dataFile("kinodynamic/tiny.json") + "' --seed 3 --nodes 30 --quiet" +
           " --report '' --json --out '" + out.string() + "'");
  INFO(r.err << r.out);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  REQUIRE(summary.at("refinement").at("ran") == true);
  REQUIRE(summary.at("refinement").at("success") == true);
  CHECK(summary.at("stage") == "refined");
  CHECK(summary.at("refinement").at("linear_solver") == "ldlt");
  CHECK(summary.at("refinement").at("mumps_fallback") == false);
  const Trajectory refined = readTrajectoryFile(out.string());
  CHECK(refined.verification.at("refinement").at("linear_solver") == "ldlt");
  CHECK(refined.stage == "refined");
  CHECK(refined.control_interpolation == ControlInterpolation::Linear);
  CHECK(summary.at("duration").get<double>() <
        0.7 * summary.at("planner").at("duration").get<double>());
  CHECK(summary.at("verification").at("passed") == true);
  // The file is the contract: what it stores, replayed, passes.
  CHECK(verifyTrajectory(loadMap(dataFile("kinodynamic/tiny.json")), refined).passed);
}

TEST_CASE("plan: a failed refinement keeps the verified OMPL trajectory, warns, exits 0",
          "[plan][cli]") {
  const fs::path out = scratch("kept.json");
  // Far too little time for Ipopt: it stops with Maximum_CpuTime_Exceeded.
  const CliResult r =
      plan("'" + dataFile("kinodynamic/tiny.json") + "' --seed 3 --refine-time-limit 0.0001" +
           " --quiet --report '' --json --out '" + out.string() + "'");
  INFO(r.err << r.out);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  CHECK(summary.at("refinement").at("ran") == true);
  CHECK(summary.at("refinement").at("success") == false);
  CHECK(summary.at("refinement").at("ipopt_status") == "Maximum_CpuTime_Exceeded");
  CHECK(summary.at("stage") == "kinodynamic");
  CHECK(r.err.find("warning: refinement failed (Maximum_CpuTime_Exceeded") != std::string::npos);
  const Trajectory kept = readTrajectoryFile(out.string());
  CHECK(kept.stage == "kinodynamic");
  CHECK(verifyTrajectory(loadMap(dataFile("kinodynamic/tiny.json")), kept).passed);
}

TEST_CASE("plan: no solution exits 3 with one line", "[plan][cli]") {
  const fs::path out = scratch("none.json");
  fs::remove(out);
  const CliResult r = plan("'" + dataFile("kinodynamic/walled_goal.json") +
                           "' --time-limit 1 --quiet --report '' --out '" + out.string() + "'");
  CHECK(r.exit_code == 3);
  CHECK(r.err.find("no solution within 1 s") != std::string::npos);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("plan: every bad map exits 1 with its one-line message and writes nothing",
          "[plan][cli]") {
  const fs::path dir = dataFile("bad_maps");
  const nlohmann::json expected = nlohmann::json::parse(readText(dir / "expected.json"));
  const fs::path out = scratch("bad.json"), report = scratch("bad.svg");
  int cases = 0;
  for (const auto& [file, message] : expected.items()) {
    fs::remove(out);
    fs::remove(report);
    const CliResult r = plan("'" + (dir / file).string() + "' --quiet --out '" + out.string() +
                             "' --report '" + report.string() + "'");
    INFO(file << ": " << r.err);
    CHECK(r.exit_code == 1);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.err.find(message.get<std::string>()) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
    CHECK_FALSE(fs::exists(report));
    ++cases;
  }
  CHECK(cases >= 30);
}

TEST_CASE("plan: --linear-solver mumps refines with MUMPS", "[plan][cli]") {
  const CliResult r =
      plan("'" + dataFile("kinodynamic/tiny.json") +
           "' --seed 3 --nodes 30 --quiet --report '' --json --linear-solver mumps" + " --out '" +
           scratch("mumps.json").string() + "'");
  INFO(r.err << r.out);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  REQUIRE(summary.at("refinement").at("success") == true);
  CHECK(summary.at("refinement").at("linear_solver") == "mumps");
}

TEST_CASE("plan: bad options exit 2 with one line naming the option", "[plan][cli]") {
  const std::string map = "'" + dataFile("kinodynamic/tiny.json") + "' --quiet --report ''";
  const struct {
    std::string args, message;
    int code;
  } cases[] = {
      {" --planner RRTstar", "--planner: unknown planner 'RRTstar' (SST, RRT, KPIECE1, EST, PDST)",
       2},
      {" --time-limit -2", "--time-limit: must be a positive number of seconds", 2},
      {" --condition cone", "--condition: must be 'exact' (Theorem 1) or 'ball' (Theorem 2)", 2},
      {" --nodes 1", "--nodes: expected a whole number in [2, 10000], got '1'", 2},
      {" --linear-solver ma57", "--linear-solver: must be ldlt or mumps, not \"ma57\"", 2},
      {" --seed banana", "--seed", 2},
  };
  for (const auto& c : cases) {
    const CliResult r = plan(map + c.args);
    INFO(c.args << ": " << r.err);
    CHECK(r.exit_code == c.code);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.err.find(c.message) != std::string::npos);
  }
  const CliResult missing = plan("no_such_map_anywhere --quiet");
  CHECK(missing.exit_code == 1);
  CHECK(missing.err.find("map") != std::string::npos);
}

TEST_CASE("plan: a trajectory that fails verification exits 4 and writes nothing", "[plan][cli]") {
  // A tolerance of 0 on replay vs stored states: the planner's RK4 states and the adaptive
  // replay differ by round-off at least, so the search's own trajectory fails its check.
  const fs::path out = scratch("failed.json"), report = scratch("failed.svg");
  for (const fs::path& file : {out, report}) std::ofstream(file) << "an earlier result\n";
  const CliResult r = plan("'" + dataFile("kinodynamic/tiny.json") +
                           "' --seed 1 --deviation-tolerance 0 --quiet --json --out '" +
                           out.string() + "' --report '" + report.string() + "'");
  INFO(r.err << r.out);
  REQUIRE(r.exit_code == 4);
  CHECK(r.err.find("failed verification; nothing was written") != std::string::npos);
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  CHECK(summary.at("planner").at("solved") == true);
  CHECK(summary.at("planner").at("verification").at("passed") == false);
  CHECK(summary.at("refinement").at("ran") == false);  // only a verified trajectory is refined
  CHECK(summary.at("verification").at("violations").at(0).at("what") == "deviation");
  CHECK(summary.at("out").is_null());
  CHECK(summary.at("report").is_null());
  for (const fs::path& file : {out, report}) CHECK(readText(file) == "an earlier result\n");
  // The same run at the default tolerance passes and writes both.
  const CliResult ok =
      plan("'" + dataFile("kinodynamic/tiny.json") + "' --seed 1 --no-refine --quiet --out '" +
           out.string() + "' --report '" + report.string() + "'");
  REQUIRE(ok.exit_code == 0);
  CHECK(readTrajectoryFile(out.string()).stage == "kinodynamic");
  CHECK(readText(report).find("verification PASSED") != std::string::npos);
  fs::remove(out);
  fs::remove(report);
}

TEST_CASE("plan: an output path that cannot be written is refused before the search",
          "[plan][cli]") {
  const fs::path file = scratch("not_a_folder");
  std::ofstream(file) << "a regular file\n";
  const std::string map = "'" + dataFile("kinodynamic/walled_goal.json") + "' --time-limit 5";
  // Not --quiet: a search would print progress lines (and the no-solution line) on stderr.
  for (const std::string option : {"--out", "--report"}) {
    const std::string other = option == "--out" ? " --report ''" : "";
    const CliResult r =
        plan(map + other + " " + option + " '" + (file / "trajectory.json").string() + "'");
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.err.rfind("omniplan: " + option + ": cannot write '", 0) == 0);
    CHECK(r.err.find("is not a folder") != std::string::npos);
  }
  CHECK(readText(file) == "a regular file\n");
  fs::remove(file);
}

TEST_CASE("plan: --condition ball refines with the Theorem 2 ball, verified", "[plan][cli]") {
  const fs::path out = scratch("ball.json");
  const CliResult r = plan("'" + dataFile("kinodynamic/tiny.json") +
                           "' --seed 3 --nodes 30 --condition ball --quiet --report '' --json" +
                           " --out '" + out.string() + "'");
  INFO(r.err << r.out);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  CHECK(summary.at("refinement").at("condition") == "ball");
  CHECK(summary.at("refinement").at("success") == true);
  CHECK(summary.at("stage") == "refined");
  const Trajectory refined = readTrajectoryFile(out.string());
  CHECK(refined.verification.at("refinement").at("condition") == "ball");
  // The ball is inside the exact condition's set: the replay passes the exact check.
  const VerificationReport again =
      verifyTrajectory(loadMap(dataFile("kinodynamic/tiny.json")), refined);
  CHECK(again.passed);
  CHECK(again.min_reaction_margin ==
        Approx(summary.at("refinement").at("min_reaction_margin").get<double>()).margin(1e-9));
  fs::remove(out);
}
