// `omniplan verify` over the uncertainty box and `plan`'s closed-loop check, as a user runs them:
// the runs (nominal, vertices, samples), the same figures for the same seed, the block taken from
// the option else the trajectory's, bad blocks refused with one line, and plan's record.
#include <unistd.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <string>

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

std::string dataFile(const std::string& name) {
  return std::string(OMNIPLAN_TEST_DATA_DIR) + "/" + name;
}

// A refined plan of the tiny map under a small uncertainty block, made once per process: plan
// runs its closed-loop check on it (2 mass corners × 8 offset directions, 5 samples).
// Its report is robustPlanReport().
fs::path robustPlanReport() {
  return fs::temp_directory_path() /
         ("omniplan_verify_cli_plan_" + std::to_string(::getpid()) + ".svg");
}

const fs::path& robustPlan() {
  static const fs::path out = [] {
    const fs::path file = omniplan::test::temporaryPath("omniplan_verify_cli", ".json");
    const CliResult r = runCli("plan " + quoted(dataFile("kinodynamic/tiny.json")) +
                               " --seed 3 --nodes 30 --quiet --routes 1 --report " +
                               quoted(robustPlanReport().string()) +
                               " --uncertainty '{\"mass\": 0.03, \"com_offset\": 0.003}'" +
                               " --closed-loop-samples 5 --out " + quoted(file.string()));
    INFO(r.err << r.out);
    REQUIRE(r.exit_code == 0);
    return file;
  }();
  return out;
}

int lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

}  // namespace

TEST_CASE("plan with an uncertainty block records its closed-loop check in the file",
          "[verify][cli]") {
  const Trajectory tr = readTrajectoryFile(robustPlan().string());
  REQUIRE(tr.uncertainty);
  CHECK(tr.uncertainty->mass == 0.03);
  REQUIRE(tr.feedback);
  CHECK(tr.feedback->voltage_reserve == Approx(0.1 * tr.voltage_limit));  // the default U_reserve
  const nlohmann::json& closed = tr.verification.at("closed_loop");
  CHECK(closed.at("passed") == true);
  CHECK(closed.at("runs") == 1 + 16 + 5);
  CHECK(closed.at("failed") == 0);
  CHECK(closed.at("worst").at("max_tracking_error").get<double>() < 0.05);
  // Its report draws the band over those runs and the tracking error.
  const std::string svg = omniplan::test::readText(robustPlanReport());
  fs::remove(robustPlanReport());
  CHECK(svg.find("band over 22 closed-loop runs") != std::string::npos);
  CHECK(svg.find("max over 22 runs") != std::string::npos);
}

TEST_CASE("verify: nominal, every vertex and the seeded samples, the same figures for one seed",
          "[verify][cli]") {
  const std::string traj =
      quoted(robustPlan().string()) + " --map " + quoted(dataFile("kinodynamic/tiny.json"));
  // The trajectory's own block (mass, com_offset): 1 + 2 × 8 + 7 runs.
  const CliResult own = runCli("verify " + traj + " --samples 7 --seed 4 --json --quiet");
  INFO(own.err << own.out);
  REQUIRE(own.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(own.out);
  CHECK(j.at("runs") == 24);
  CHECK(j.at("vertices") == 16);
  CHECK(j.at("samples") == 7);
  CHECK(j.at("uncertainty").at("mass") == 0.03);
  CHECK(j.at("all")[0].at("label") == "nominal");
  CHECK(j.at("all")[23].at("label") == "sample 7");
  // The exact vehicle tracks its own plan to a millimetre.
  CHECK(j.at("nominal").at("max_tracking_error").get<double>() <= 1e-3);
  const CliResult again = runCli("verify " + traj + " --samples 7 --seed 4 --json --quiet");
  CHECK(again.out == own.out);
  const nlohmann::json other =
      nlohmann::json::parse(runCli("verify " + traj + " --samples 7 --seed 5 --json --quiet").out);
  CHECK(other.at("all")[23] != j.at("all")[23]);
  CHECK(other.at("all")[16] == j.at("all")[16]);  // the vertices do not depend on the seed

  // The option replaces the file's block: motor_c1 alone, 2 vertices, progress on stderr.
  const CliResult given =
      runCli("verify " + traj + " --samples 3 --uncertainty " + quoted("{\"motor_c1\": 0.02}"));
  INFO(given.err << given.out);
  REQUIRE(given.exit_code == 0);
  CHECK(given.out.find(": 6 runs (nominal, 2 vertices, 3 samples, seed 1)") != std::string::npos);
  CHECK(given.err.find("verify: 6 of 6 closed-loop runs") != std::string::npos);

  // --report: the band over the runs beside the nominal curves, and the tracking error.
  const fs::path svg = omniplan::test::temporaryPath("omniplan_verify_cli", ".svg");
  const CliResult drawn =
      runCli("verify " + traj + " --samples 3 --quiet --report " + quoted(svg.string()));
  REQUIRE(drawn.exit_code == 0);
  const std::string text = omniplan::test::readText(svg);
  fs::remove(svg);
  CHECK(text.find("band over 20 closed-loop runs") != std::string::npos);
  CHECK(text.find("max over 20 runs") != std::string::npos);
}

TEST_CASE("verify: a bad uncertainty block is refused with one line", "[verify][cli]") {
  const std::string traj =
      quoted(robustPlan().string()) + " --map " + quoted(dataFile("kinodynamic/tiny.json"));
  for (const auto& [block, field] :
       {std::pair{"{\"mass\": -0.1}", "--uncertainty.mass"},
        std::pair{"{\"mas\": 0.1}", "--uncertainty.mas"},
        std::pair{"{\"mass\": 1.5}", "--uncertainty.mass"}, std::pair{"[1]", "--uncertainty"},
        std::pair{"{mass", "--uncertainty"}}) {
    const CliResult r = runCli("verify " + traj + " --uncertainty " + quoted(block));
    INFO(block << ": " << r.err);
    CHECK(r.exit_code == 2);  // a bad option's value: a usage error
    CHECK(lines(r.err) == 1);
    CHECK(r.err.rfind(std::string("omniplan: ") + field + ": ", 0) == 0);
    CHECK(r.out.empty());
  }
}

TEST_CASE("verify and plan: bad --feedback-weights are refused with one line", "[verify][cli]") {
  const std::string traj =
      quoted(robustPlan().string()) + " --map " + quoted(dataFile("kinodynamic/tiny.json"));
  for (const auto& [weights, field] :
       {std::pair{"{\"position\": 0}", "--feedback-weights.position"},
        std::pair{"{\"position\": -1}", "--feedback-weights.position"},
        std::pair{"{\"positon\": 0.01}", "--feedback-weights.positon"},
        std::pair{"[1]", "--feedback-weights"}, std::pair{"{position", "--feedback-weights"}}) {
    for (const std::string& command :
         {"verify " + traj, "plan " + quoted(dataFile("kinodynamic/tiny.json")) + " --out ''"}) {
      const CliResult r = runCli(command + " --feedback-weights " + quoted(weights));
      INFO(command << " " << weights << ": " << r.err);
      CHECK(r.exit_code == 2);
      CHECK(lines(r.err) == 1);
      CHECK(r.err.rfind(std::string("omniplan: ") + field + ": ", 0) == 0);
      CHECK(r.out.empty());
    }
  }
}

TEST_CASE("verify --feedback-weights recomputes the gains: looser weights track worse",
          "[verify][cli]") {
  const std::string traj = quoted(robustPlan().string()) + " --map " +
                           quoted(dataFile("kinodynamic/tiny.json")) +
                           " --samples 5 --json --quiet";
  auto worstTracking = [&](const std::string& extra) {
    const CliResult r = runCli("verify " + traj + extra);
    INFO(r.err);
    REQUIRE((r.exit_code == 0 || r.exit_code == 4));
    const nlohmann::json j = nlohmann::json::parse(r.out);
    double worst = 0;
    for (const nlohmann::json& run : j.at("all"))
      worst = std::max(worst, run.at("max_tracking_error").get<double>());
    return worst;
  };
  const double file_gains = worstTracking("");
  // The file's gains are the default weights' (plan wrote them): recomputing them changes nothing.
  CHECK(worstTracking(" --feedback-weights '{}'") == Approx(file_gains).epsilon(1e-9));
  // Ten times the position and speed scales: weaker gains, a larger tracking error.
  CHECK(worstTracking(" --feedback-weights '{\"position\": 0.01, \"speed\": 0.1}'") >
        2 * file_gains);
}
