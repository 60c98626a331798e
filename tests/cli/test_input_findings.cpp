// Issue 12's findings 2, 3, 7-11 as regressions through the real program: every loop bounded,
// every failure one line naming its field with the exit code of the one rule (1 a bad file,
// 2 a bad command line), no inf/nan printed, no output replaced by a failed run.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "test_support/run_cli.hpp"

namespace {

using nlohmann::json;
using omniplan::test::CliResult;
using omniplan::test::runCli;
using omniplan::test::temporaryPath;
namespace fs = std::filesystem;

const std::string kSource = OMNIPLAN_SOURCE_DIR;
const std::string kVehicle = kSource + "/maps/vehicles/paper_symmetric.json";
const std::string kExample1 = kSource + "/benchmarks/paper/example1.json";
const std::string kSCurve = kSource + "/maps/paths/s_curve.json";
const std::string kCorridor = kSource + "/maps/corridor.json";

json readJson(const std::string& file) {
  return json::parse(omniplan::test::readText(file));
}

// A shipped file as JSON with its vehicle path made absolute, so that a copy elsewhere loads.
json shipped(const std::string& file) {
  json j = readJson(file);
  if (j.contains("vehicle") && j["vehicle"].is_string())
    j["vehicle"] = (fs::path(file).parent_path() / j["vehicle"].get<std::string>())
                       .lexically_normal()
                       .string();
  return j;
}

std::string writeJson(const json& j) {
  return omniplan::test::writeTemporaryFile(j.dump()).string();
}

// The failure is one line "omniplan: <field>: …" and the exit code is `code`.
void requireRefused(const CliResult& r, int code, const std::string& field) {
  INFO("stderr: " << r.err << "stdout: " << r.out);
  REQUIRE(r.exit_code == code);
  REQUIRE(r.err.rfind("omniplan: " + field + ": ", 0) == 0);
  REQUIRE(r.err.find('\n') == r.err.size() - 1);
}

}  // namespace

TEST_CASE("finding 2: simulate runs are bounded and refused at their field", "[cli][findings]") {
  json scenario = shipped(kExample1);
  SECTION("huge constant voltages") {
    scenario["control"] = {{"type", "constant"}, {"U", {1e6, 0, 0}}};
    requireRefused(runCli("simulate '" + writeJson(scenario) + "'"), 1, "scenario.control.U[0]");
  }
  SECTION("an astronomical duration") {
    scenario["duration"] = 1e308;
    requireRefused(runCli("simulate '" + writeJson(scenario) + "'"), 1, "scenario.duration");
    requireRefused(runCli("simulate '" + kExample1 + "' --duration 1e308"), 2, "--duration");
  }
  SECTION("a step or tolerance no integrator can take") {
    for (const char* key : {"max_step", "abs_tol", "rel_tol"}) {
      json s = scenario;
      s["integrator"] = {{key, 1e-300}};
      requireRefused(runCli("simulate '" + writeJson(s) + "'"), 1,
                     std::string("scenario.integrator.") + key);
    }
  }
  SECTION("the largest accepted voltage ends (bounded steps), finite or refused") {
    scenario["control"] = {{"type", "constant"}, {"U", {1e4, -1e4, 1e4}}};
    const auto samples = temporaryPath("samples", ".csv");
    const CliResult r =
        runCli("simulate '" + writeJson(scenario) + "' --samples '" + samples.string() + "'");
    INFO(r.err);
    REQUIRE((r.exit_code == 0 || r.exit_code == 1));
    if (r.exit_code == 1) {
      REQUIRE(r.err.rfind("omniplan: scenario.", 0) == 0);
    } else {
      const std::string csv = omniplan::test::readText(samples);
      REQUIRE(csv.find("nan") == std::string::npos);
      REQUIRE(csv.find("inf") == std::string::npos);
    }
    fs::remove(samples);
  }
  SECTION("a sample interval giving too many samples") {
    scenario["duration"] = 1e4;
    scenario["sample_interval"] = 1e-6;
    requireRefused(runCli("simulate '" + writeJson(scenario) + "'"), 1, "scenario.sample_interval");
  }
}

TEST_CASE("finding 2: circle and profile refuse a friction that stretches them without end",
          "[cli][findings]") {
  requireRefused(runCli("circle --friction 1e-300"), 2, "--friction");
  requireRefused(runCli("circle --friction 1e-9 --laps 1"), 2, "--friction");
  requireRefused(runCli("profile '" + kSCurve + "' --friction 1e-12"), 2, "--friction");
  json map = shipped(kCorridor);
  map["limits"]["friction"] = 1e-12;
  requireRefused(runCli("plan '" + writeJson(map) + "' --quiet"), 1, "map.limits.friction");
  json path = shipped(kSCurve);
  path["limits"]["friction"] = 1e-12;
  requireRefused(runCli("profile '" + writeJson(path) + "'"), 1, "path.limits.friction");
}

TEST_CASE("finding 3: no 'omniplan: error:' without a field", "[cli][findings]") {
  SECTION("bench --runs 2000000000") {
    requireRefused(runCli("bench corridor --runs 2000000000 --out '" +
                          temporaryPath("bench", ".log").string() + "'"),
                   2, "--runs");
  }
  SECTION("simulate with U = 1e300") {
    json scenario = shipped(kExample1);
    scenario["control"]["U"] = {1e300, 0, 0};
    requireRefused(runCli("simulate '" + writeJson(scenario) + "'"), 1, "scenario.control.U[0]");
  }
  json map = shipped(kCorridor);
  SECTION("start.theta = 1e300") {
    map["start"]["theta"] = 1e300;
    requireRefused(runCli("plan '" + writeJson(map) + "' --quiet"), 1, "map.start.theta");
  }
  SECTION("bounds of +-1e308") {
    map["bounds"]["x"] = {-1e308, 1e308};
    requireRefused(runCli("plan '" + writeJson(map) + "' --quiet"), 1, "map.bounds.x[0]");
  }
  SECTION("a voltage limit of 1e308") {
    map["limits"]["voltage"] = 1e308;
    requireRefused(runCli("plan '" + writeJson(map) + "' --quiet"), 1, "map.limits.voltage");
  }
}

TEST_CASE("finding 7: unknown keys in vehicles refused, top level and per wheel, inline too",
          "[cli][findings]") {
  json vehicle = readJson(kVehicle);
  json top = vehicle;
  top["colour"] = "red";
  requireRefused(runCli("vehicle '" + writeJson(top) + "'"), 1, "vehicle.colour");
  json wheel = vehicle;
  wheel["wheels"][1]["tyre"] = 1;
  requireRefused(runCli("vehicle '" + writeJson(wheel) + "'"), 1, "vehicle.wheels[1].tyre");

  json map = shipped(kCorridor);
  map["vehicle"] = top;
  requireRefused(runCli("plan '" + writeJson(map) + "' --quiet"), 1, "map.vehicle.colour");
  json scenario = shipped(kExample1);
  scenario["vehicle"] = wheel;
  requireRefused(runCli("simulate '" + writeJson(scenario) + "'"), 1,
                 "scenario.vehicle.wheels[1].tyre");
  json path = shipped(kSCurve);
  path["vehicle"] = top;
  requireRefused(runCli("profile '" + writeJson(path) + "'"), 1, "path.vehicle.colour");
  json trajectory = readJson(kSource + "/tests/fuzz/seeds/trajectory_open_field.json");
  trajectory["vehicle"]["wheels"][0]["tyre"] = 1;
  requireRefused(runCli("profile '" + writeJson(trajectory) + "'"), 1,
                 "trajectory.vehicle.wheels[0].tyre");
}

TEST_CASE("finding 7: whole-number options are range-checked, never wrapped", "[cli][findings]") {
  requireRefused(runCli("plan --seed -1 --quiet"), 2, "--seed");
  requireRefused(runCli("plan --seed 18446744073709551616 --quiet"), 2, "--seed");
  requireRefused(runCli("plan --max-iterations -1 --quiet"), 2, "--max-iterations");
  requireRefused(runCli("plan --nodes 1e3 --quiet"), 2, "--nodes");
  requireRefused(runCli("circle --samples -5"), 2, "--samples");
}

TEST_CASE("finding 7: a path description must be text", "[cli][findings]") {
  json path = shipped(kSCurve);
  path["description"] = true;
  requireRefused(runCli("profile '" + writeJson(path) + "'"), 1, "path.description");
}

TEST_CASE("finding 8: no inf or nan printed for finite input", "[cli][findings]") {
  requireRefused(runCli("reactions '" + kVehicle + "' --v 1e308,1e308,1e308 --u 0,0,0"), 2, "--v");
  requireRefused(runCli("reactions '" + kVehicle + "' --v 0,0,0 --u 1e300,0,0"), 2, "--u");
  requireRefused(runCli("reactions '" + kVehicle + "' --v 0,0,0 --u 0,0,0 --margin 1e308"), 2,
                 "--margin");
  requireRefused(runCli("simulate '" + kExample1 + "' --margin 1e308"), 2, "--margin");
  // At the edge of the ranges the numbers stay finite.
  const CliResult edge = runCli("reactions '" + kVehicle + "' --v 1000,-1000,1000 --u 1e4,0,-1e4");
  INFO(edge.err);
  REQUIRE(edge.exit_code == 0);
  REQUIRE(edge.out.find("nan") == std::string::npos);
  REQUIRE(edge.out.find("inf") == std::string::npos);
}

TEST_CASE("finding 9: output paths checked before the work, a failed run replaces nothing",
          "[cli][findings]") {
  const fs::path folder = temporaryPath("outputs", "");
  fs::create_directories(folder);
  const fs::path existing = folder / "c.json", blocker = folder / "afile";
  std::ofstream(existing) << "keep me";
  std::ofstream(blocker) << "a regular file";
  const std::string bad_report = (blocker / "r.svg").string();
  const auto unchanged = [&] { return omniplan::test::readText(existing) == "keep me"; };

  requireRefused(
      runCli("circle --laps 1 --out '" + existing.string() + "' --report '" + bad_report + "'"), 2,
      "--report");
  REQUIRE(unchanged());
  requireRefused(runCli("profile '" + kSCurve + "' --out '" + existing.string() + "' --report '" +
                        bad_report + "'"),
                 2, "--report");
  REQUIRE(unchanged());
  requireRefused(runCli("simulate '" + kExample1 + "' --samples '" + bad_report + "'"), 2,
                 "--samples");
  requireRefused(runCli("plan corridor --quiet --out '" + existing.string() + "' --report '" +
                        bad_report + "'"),
                 2, "--report");
  REQUIRE(unchanged());
  // bench refuses a folder as --out before any run (the message, not a log of failed runs).
  requireRefused(runCli("bench corridor --runs 1 --planners SST --out '" + folder.string() + "'"),
                 2, "--out");
  fs::remove_all(folder);
}

TEST_CASE("finding 11: an out-of-range option value is a usage error (2) in every subcommand",
          "[cli][findings]") {
  requireRefused(runCli("circle --radius -1"), 2, "--radius");
  requireRefused(runCli("circle --voltage-limit 0"), 2, "--voltage-limit");
  requireRefused(runCli("profile '" + kSCurve + "' --margin -1"), 2, "--margin");
  requireRefused(runCli("simulate '" + kExample1 + "' --duration -1"), 2, "--duration");
  requireRefused(runCli("plan corridor --time-limit -1 --quiet"), 2, "--time-limit");
  requireRefused(runCli("bench corridor --jobs 0"), 2, "--jobs");
  requireRefused(runCli("reactions '" + kVehicle + "' --v 0,0 --u 0,0,0"), 2, "--v");
}

TEST_CASE("a --voltage-limit too large for a double is refused: only the literal inf is no limit",
          "[cli][findings]") {
  // 1e999 was read as inf and ran as "no limit"; the JSON loaders refuse such a number too.
  for (const std::string limit : {"1e999", "-1e999", "INF", "infinity"}) {
    INFO(limit);
    const CliResult profile = runCli("profile '" + kSCurve + "' --voltage-limit " + limit);
    requireRefused(profile, 2, "--voltage-limit");
    CHECK(profile.err.find("must be a finite number or inf (no limit), got '" + limit + "'") !=
          std::string::npos);
    requireRefused(runCli("circle --voltage-limit " + limit), 2, "--voltage-limit");
  }
}

TEST_CASE("finding 11: a start velocity outside the planner's box is refused at its field",
          "[cli][findings]") {
  json map = shipped(kCorridor);
  map["start"]["v"] = {100, 0, 0};
  const CliResult r = runCli("plan '" + writeJson(map) + "' --quiet");
  INFO(r.err);
  REQUIRE(r.exit_code == 1);
  REQUIRE(r.err.rfind("omniplan: map.start", 0) == 0);
}

TEST_CASE("finding 10: profile passes its own check at any voltage limit, first passes unchanged",
          "[cli][findings]") {
  for (const std::string limit : {"inf", "60"}) {
    const CliResult r = runCli("profile '" + kSCurve + "' --json --voltage-limit " + limit);
    INFO(limit << ": " << r.err);
    REQUIRE(r.exit_code == 0);
    const json j = json::parse(r.out);
    // The replay (an independent integration) holds N_i >= eps within the tolerance, because
    // the profile was solved again with a raised eps.
    REQUIRE(j.at("verification").at("passed") == true);
    REQUIRE(j.at("verification").at("min_reaction_margin").get<double>() >= -0.01);
    REQUIRE(j.at("reaction_margin_added").get<double>() > 0);
  }
  const CliResult plain = runCli("profile '" + kSCurve + "' --json");
  REQUIRE(plain.exit_code == 0);
  const json j = json::parse(plain.out);
  REQUIRE(j.at("reaction_margin_added").get<double>() == 0);
  REQUIRE(j.at("min_time").get<double>() == Approx(3.0526).margin(5e-5));  // docs/profiles.md §4
}

TEST_CASE("finding 10: a plan --no-refine trajectory is refused by profile at its interpolation",
          "[cli][findings]") {
  // Before: exit 4 at min N - eps = -1.6 N (open_field seed 1), read as "unsafe" although the
  // path only has kinks at the constant-voltage joins (docs/profiles.md §4).
  const fs::path trajectory = temporaryPath("no_refine", ".json");
  const CliResult planned =
      runCli("plan '" + kSource + "/maps/open_field.json' --seed 1 " +
             "--no-refine --quiet --report '' --out '" + trajectory.string() + "'");
  INFO(planned.err);
  REQUIRE(planned.exit_code == 0);
  REQUIRE(readJson(trajectory.string()).at("control_interpolation") == "zero_order_hold");
  requireRefused(runCli("profile '" + trajectory.string() + "'"), 1,
                 "trajectory.control_interpolation");
  // A refined trajectory of the same map is still timed (its own independent check).
  const fs::path refined = temporaryPath("refined", ".json");
  REQUIRE(runCli("plan '" + kSource +
                 "/maps/open_field.json' --seed 1 --quiet --report '' --out '" + refined.string() +
                 "'")
              .exit_code == 0);
  const CliResult timed = runCli("profile '" + refined.string() + "' --json");
  INFO(timed.err);
  REQUIRE(timed.exit_code == 0);
  REQUIRE(json::parse(timed.out).at("verification").at("passed") == true);
}

TEST_CASE("finding 11: plan --quiet writes nothing on stderr, OMPL's messages included",
          "[cli][findings]") {
  // A search that fails (an exit-3 line is the only output) and one that succeeds. The failure
  // is the iteration cap's, not the clock's: no machine is fast enough to solve it in 100.
  const CliResult failed =
      runCli("plan '" + kCorridor + "' --max-iterations 100 --no-refine --quiet --report ''");
  REQUIRE(failed.exit_code == 3);
  REQUIRE(failed.err.rfind("omniplan plan: no solution", 0) == 0);
  REQUIRE(failed.err.find('\n') == failed.err.size() - 1);
  const CliResult solved =
      runCli("plan '" + kSource + "/maps/open_field.json' --seed 2 --quiet --report '' --out '" +
             temporaryPath("quiet", ".json").string() + "'");
  INFO(solved.err);
  REQUIRE(solved.exit_code == 0);
  REQUIRE(solved.err.empty());
}

TEST_CASE("property case 3728: a circle speed-up too slow to run in time is refused at --radius",
          "[cli][findings]") {
  // paper_mecanum with motor_c2 = 250 (10^6 times the shipped value, inside the vehicle range)
  // crawls towards w*; the fixed heading's speed-up ran 10^7 RK4 steps of phase-dependent rows
  // (past the property test's 120 s). Now every run in time stops at 1000 s of simulated time.
  json vehicle = readJson(kSource + "/maps/vehicles/paper_mecanum.json");
  vehicle["motor_c2"] = 250;
  const std::string file = writeJson(vehicle);
  for (const std::string heading : {"fixed", "tangent"}) {
    const CliResult r = runCli("circle '" + file + "' --radius 1 --heading " + heading);
    INFO(heading);
    requireRefused(r, 2, "--radius");
    REQUIRE(r.err.find("speed-up from rest has not reached 99% of w*") != std::string::npos);
  }
}
