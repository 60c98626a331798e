// `omniplan plan GRID.yaml --start … --goal …` and the overriding options (docs/grids.md §5): a
// bare grid plans, and each bad value is one line naming its option, exit 2, nothing written.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "omniplan/core/trajectory_io.hpp"
#include "test_support/run_cli.hpp"

namespace fs = std::filesystem;
using omniplan::test::CliResult;

namespace {

const std::string kRoom = std::string(OMNIPLAN_TEST_DATA_DIR) + "/grid/room.yaml";

CliResult plan(const std::string& arguments) {
  return omniplan::test::runCli("plan '" + kRoom + "' --quiet --report '' " + arguments);
}

void requireRefused(const std::string& arguments, const std::string& line) {
  const fs::path out = omniplan::test::temporaryPath("omniplan_grid_cli", ".json");
  const CliResult r = plan(arguments + " --out '" + out.string() + "'");
  INFO(arguments << "\n" << r.err);
  CHECK(r.exit_code == 2);
  CHECK(r.err == "omniplan: " + line + "\n");
  CHECK_FALSE(fs::exists(out));
}

}  // namespace

TEST_CASE("plan on a bare occupancy grid writes a verified trajectory") {
  const fs::path out = omniplan::test::temporaryPath("omniplan_grid_cli", ".json");
  const CliResult r = plan(
      "--start 0.5,1.2,0 --goal 2.5,1.2,0 --routes 1 --jobs 1 --nodes 40 "
      "--out '" +
      out.string() + "'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const omniplan::Trajectory t = omniplan::readTrajectoryFile(out.string());
  CHECK(t.map == "room");
  CHECK(t.stage == "refined");
  CHECK(t.voltage_limit == 40);  // a bare grid's limits are the shipped maps'
  CHECK(t.reaction_margin == 1);
  fs::remove(out);
}

TEST_CASE("plan's pose and limit options on a grid name the option") {
  requireRefused("--start 0.5,1.2 --goal 2.5,1.2,0",
                 "--start: must be X,Y,THETA (three finite numbers, m, m, rad), is '0.5,1.2'");
  requireRefused("--start 0.5,1.2,0", "--goal: a bare occupancy grid needs a goal pose");
  requireRefused("--start 1.525,1.225,0 --goal 2.5,1.2,0",
                 "--start: in a blocked cell of the occupancy grid (column 30, row 24: occupied)");
  requireRefused("--start 0.5,1.2,0 --goal 2.5,1.2,0 --voltage 0",
                 "--voltage: must be in (0, 10000] V");
}
