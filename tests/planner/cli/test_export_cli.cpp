// `omniplan export` on a planned file, as a user runs it: --knots round-trips (its rows are the
// file's t, states, controls and reactions, digit for digit, in CSV and in JSON); --rate gives
// t_0, t_0 + 1/rate, ..., t_n; bad options and files get one line, a non-zero exit and no file.
#include <catch2/catch.hpp>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "omniplan/core/trajectory_io.hpp"
#include "test_support/run_cli.hpp"

namespace fs = std::filesystem;
using namespace omniplan;
using omniplan::test::CliResult;
using omniplan::test::runCli;

namespace {

std::string quoted(const std::string& text) {
  return "'" + text + "'";
}

// A refined plan of the tiny map, made once per process.
const fs::path& plannedFile() {
  static const fs::path out = [] {
    const fs::path file = omniplan::test::temporaryPath("omniplan_export_cli", ".json");
    const CliResult r = runCli(
        "plan " + quoted(std::string(OMNIPLAN_TEST_DATA_DIR) + "/kinodynamic/tiny.json") +
        " --seed 2 --nodes 30 --routes 1 --quiet --report '' --out " + quoted(file.string()));
    INFO(r.err << r.out);
    REQUIRE(r.exit_code == 0);
    return file;
  }();
  return out;
}

// The rows of a CSV text after its header line, each parsed with strtod (exact for shortest
// round-trip text).
std::vector<std::vector<double>> csvRows(const std::string& text, std::string& header) {
  std::istringstream in(text);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::strtod(cell.c_str(), nullptr));
    rows.push_back(row);
  }
  return rows;
}

// Each row equals the file's knot: t, the state, the controls (columns 10–12) and the
// reactions (16–18), exactly.
void checkKnotRows(const Trajectory& tr, const std::vector<std::vector<double>>& rows) {
  REQUIRE(rows.size() == tr.t.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    REQUIRE(rows[k].size() == 19);
    CHECK(rows[k][0] == tr.t[k]);
    for (int i = 0; i < 6; ++i) CHECK(rows[k][1 + i] == tr.states[k](i));
    for (int i = 0; i < 3; ++i) {
      CHECK(rows[k][10 + i] == tr.controls[k](i));
      CHECK(rows[k][16 + i] == tr.reactions[k](i));
    }
  }
}

}  // namespace

TEST_CASE("export --knots round-trips the file's knots in CSV and JSON", "[export][cli]") {
  const Trajectory tr = readTrajectoryFile(plannedFile().string());
  REQUIRE(tr.stage == "refined");
  const CliResult csv = runCli("export " + quoted(plannedFile().string()) + " --knots");
  REQUIRE(csv.exit_code == 0);
  std::string header;
  const auto rows = csvRows(csv.out, header);
  CHECK(header ==
        "t,x,y,theta,v1,v2,v3,x_rate,y_rate,theta_rate,U1,U2,U3,wheel_rate1,wheel_rate2,"
        "wheel_rate3,N1,N2,N3");
  checkKnotRows(tr, rows);

  const fs::path out = omniplan::test::temporaryPath("omniplan_export", ".json");
  const CliResult json = runCli("export " + quoted(plannedFile().string()) +
                                " --knots --format json --out " + quoted(out.string()));
  REQUIRE(json.exit_code == 0);
  CHECK(json.out.empty());
  const nlohmann::json j = nlohmann::json::parse(omniplan::test::readText(out));
  CHECK(j.at("format") == "omniplan-samples");
  CHECK(j.at("columns").size() == 19);
  CHECK(j.at("units").size() == 19);
  checkKnotRows(tr, j.at("samples").get<std::vector<std::vector<double>>>());
  fs::remove(out);
}

TEST_CASE("export --rate samples from t_0 every 1/rate and ends at t_n", "[export][cli]") {
  const Trajectory tr = readTrajectoryFile(plannedFile().string());
  const CliResult r = runCli("export " + quoted(plannedFile().string()) + " --rate 50");
  REQUIRE(r.exit_code == 0);
  std::string header;
  const auto rows = csvRows(r.out, header);
  const double duration = tr.duration();
  REQUIRE(rows.size() >= static_cast<std::size_t>(duration * 50) + 1);
  REQUIRE(rows.size() <= static_cast<std::size_t>(duration * 50) + 2);
  CHECK(rows.front()[0] == tr.t.front());
  CHECK(rows.back()[0] == tr.t.back());
  CHECK(rows[1][0] == Approx(tr.t.front() + 0.02));
  // The first and the last row are knots: the file's rows.
  for (int i = 0; i < 6; ++i) CHECK(rows.back()[1 + i] == tr.states.back()(i));
}

TEST_CASE("export: bad input gets one line, a non-zero exit and no output file", "[export][cli]") {
  const fs::path out = omniplan::test::temporaryPath("omniplan_export_bad", ".csv");
  const std::string file = quoted(plannedFile().string());
  struct Case {
    std::string arguments, message;
    int exit_code;
  };
  const std::vector<Case> cases = {
      {"--rate 0", "omniplan: --rate: must be a positive number of samples per second\n", 2},
      {"--rate 1e12", "omniplan: --rate: gives more than 10^7 samples", 2},
      {"--format xml", "omniplan: --format: xml not in {csv,json}", 2},
      {"--rate 10 --knots", "omniplan: command line: --rate excludes --knots", 2},
  };
  for (const Case& c : cases) {
    const CliResult r =
        runCli("export " + file + " " + c.arguments + " --out " + quoted(out.string()));
    INFO(c.arguments << ": " << r.err);
    CHECK(r.exit_code == c.exit_code);
    CHECK(r.err.rfind(c.message, 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(!fs::exists(out));
  }
  const CliResult missing = runCli("export /nonexistent/t.json --out " + quoted(out.string()));
  CHECK(missing.exit_code == 1);
  CHECK(missing.err == "omniplan: trajectory: cannot read file '/nonexistent/t.json'\n");
  CHECK(!fs::exists(out));
}
