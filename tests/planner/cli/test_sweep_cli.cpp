// `omniplan sweep` as a user runs it: the table, the CSV, the SVG and --json; the same output for
// any --jobs; the base vehicle and limits taken from a map; bad options get one line naming the
// option, exit 2 and no file; the progress line only when asked for.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "test_support/run_cli.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using omniplan::test::CliResult;
using omniplan::test::readText;
using omniplan::test::runCli;
using omniplan::test::temporaryPath;

namespace {

std::string quoted(const fs::path& path) {
  return "'" + path.string() + "'";
}

// One line on stderr, "omniplan: <option>: ...", and the exit code.
void requireRefused(const CliResult& r, int code, const std::string& start) {
  INFO(r.err);
  CHECK(r.exit_code == code);
  CHECK(r.err.rfind("omniplan: " + start, 0) == 0);
  CHECK(r.err.find('\n') == r.err.size() - 1);
  CHECK(r.out.empty());
}

}  // namespace

TEST_CASE("sweep prints a table and writes the CSV and the plot", "[sweep][cli]") {
  const fs::path csv = temporaryPath("omniplan_sweep", ".csv");
  const fs::path svg = temporaryPath("omniplan_sweep", ".svg");
  const CliResult r =
      runCli("sweep --param mass=1:3:3 --out " + quoted(csv) + " --plot " + quoted(svg));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());  // not a terminal: no progress line unless asked for
  CHECK(r.out.rfind("mass  static_margin  theorem2_radius", 0) == 0);
  CHECK(r.out.find("wrote " + csv.string()) != std::string::npos);
  const std::string text = readText(csv);
  CHECK(text.rfind("mass,static_margin,theorem2_radius,max_straight_acceleration,"
                   "circle_top_speed,circle_lap_time,status,reason\n1,",
                   0) == 0);
  const std::string plot = readText(svg);
  CHECK(plot.find("<svg") != std::string::npos);
  CHECK(plot.find(">circle_lap_time<") != std::string::npos);
  fs::remove(csv);
  fs::remove(svg);
}

TEST_CASE("sweep --json is one object, the same for any --jobs", "[sweep][cli]") {
  const std::string args = "sweep --param mass=1:3:3 --param wheels[1].distance=0.1:0.2:3 --json";
  const CliResult one = runCli(args + " --jobs 1");
  const CliResult two = runCli(args + " --jobs 2");
  REQUIRE(one.exit_code == 0);
  CHECK(one.out == two.out);
  const json j = json::parse(one.out);
  REQUIRE(j.at("rows").size() == 9);
  CHECK(j.at("rows").at(4).at("mass") == 2.0);
  CHECK(j.at("rows").at(4).at("wheels[1].distance") == Approx(0.15));
  CHECK(j.at("rows").at(4).at("status") == "ok");
  CHECK(j.at("options").at("vehicle") == "paper_symmetric");
}

TEST_CASE("sweep --map: the map's vehicle and voltage, VEHICLE over the vehicle", "[sweep][cli]") {
  const std::string map = std::string(OMNIPLAN_SOURCE_DIR) + "/maps/open_field.json";
  const std::string mecanum =
      std::string(OMNIPLAN_SOURCE_DIR) + "/maps/vehicles/paper_mecanum.json";
  const CliResult r = runCli("sweep '" + mecanum + "' --map '" + map +
                             "' --param mass=3:3:1 --time-limit 5 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json j = json::parse(r.out);
  CHECK(j.at("options").at("vehicle") == "paper_mecanum");
  CHECK(j.at("options").at("voltage") == 40.0);  // open_field's limit
  CHECK(j.at("options").at("map").at("name") == "open_field");
  REQUIRE(j.at("rows").size() == 1);
  const json& row = j.at("rows").at(0);
  INFO(row.dump());
  CHECK(row.at("status") == "ok");
  CHECK(row.at("plan_duration").get<double>() > 0);
}

TEST_CASE("sweep --map on a vehicle with a motor block sweeps the block", "[sweep][cli]") {
  const std::string lab = std::string(OMNIPLAN_SOURCE_DIR) + "/maps/robotino/lab.json";
  const CliResult r =
      runCli("sweep --map '" + lab + "' --param motor.gear_ratio=16:16:1 --time-limit 5 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json j = json::parse(r.out);
  CHECK(j.at("options").at("vehicle") == "robotino2");
  REQUIRE(j.at("rows").size() == 1);
  CHECK(j.at("rows").at(0).at("motor.gear_ratio") == 16.0);
  CHECK(j.at("rows").at(0).at("status") == "ok");
  // Its c1 is derived from the block: not a key of its file.
  requireRefused(runCli("sweep --map '" + lab + "' --param motor_c1=0.1:0.2:2"), 2,
                 "--param: 'motor_c1' is no number of the vehicle file");
}

TEST_CASE("sweep refuses bad options in one line, exit 2, writing nothing", "[sweep][cli]") {
  requireRefused(runCli("sweep --param colour=1:2:3"), 2, "--param: 'colour' is no number");
  CHECK(runCli("sweep --param colour=1:2:3").err.find("known: ") != std::string::npos);
  requireRefused(runCli("sweep --param mass=1:2"), 2, "--param: must be NAME=LO:HI:N");
  requireRefused(runCli("sweep --param mass=1:2:1"), 2, "--param: 'mass=1:2:1'");
  requireRefused(runCli("sweep --param motor.gear_ratio=10:20:3"), 2,
                 "--param: 'motor.gear_ratio': the vehicle has no motor block");
  requireRefused(runCli("sweep"), 2, "command line: --param is required");
  requireRefused(runCli("sweep --param mass=1:2:2 --v 1,2"), 2, "--v: ");
  requireRefused(runCli("sweep --param mass=1:2:2 --voltage 0"), 2, "--voltage: ");
  requireRefused(runCli("sweep --param mass=1:2:2 --margin 20"), 2, "--margin: ");
  requireRefused(runCli("sweep /no/such/vehicle.json --param mass=1:2:2"), 1, "vehicle: ");

  // A pre-existing --out is left as it was when the run is refused.
  const fs::path csv = omniplan::test::writeTemporaryFile("old", "omniplan_sweep", ".csv");
  const fs::path folder = fs::temp_directory_path();  // a folder: --plot cannot write there
  requireRefused(
      runCli("sweep --param mass=1:2:2 --out " + quoted(csv) + " --plot " + quoted(folder)), 2,
      "--plot: cannot write");
  requireRefused(runCli("sweep --param colour=1:2:2 --out " + quoted(csv)), 2, "--param: ");
  CHECK(readText(csv) == "old");
  fs::remove(csv);
}

TEST_CASE("sweep's progress line: with --progress, never with --quiet", "[sweep][cli]") {
  const CliResult shown = runCli("sweep --param mass=1:3:3 --progress");
  REQUIRE(shown.exit_code == 0);
  CHECK(shown.err.find("sweep: [") != std::string::npos);
  CHECK(shown.err.find(" 3/3  elapsed ") != std::string::npos);
  const CliResult quiet = runCli("sweep --param mass=1:3:3 --progress --quiet");
  REQUIRE(quiet.exit_code == 0);
  CHECK(quiet.err.empty());
  CHECK(quiet.out == shown.out);
}
