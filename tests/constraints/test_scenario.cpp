// Scenario files, the no-overturn events and the paper reproduction (docs/model.md §8, §9); the
// simulate subcommand.
#include <unistd.h>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/constraints/scenario.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"
#include "test_support/run_cli.hpp"

using namespace omniplan;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string kPaperDir = std::string(OMNIPLAN_SOURCE_DIR) + "/benchmarks/paper/";
const std::string kVehicleFile =
    std::string(OMNIPLAN_SOURCE_DIR) + "/maps/vehicles/paper_symmetric.json";

std::size_t eventIndex(const std::string& name) {
  const auto& names = noOverturnEventNames();
  return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
}

double eventTime(const ScenarioResult& r, const std::string& name) {
  const auto& t = r.events.at(eventIndex(name));
  INFO("event " << name);
  REQUIRE(t.has_value());
  return *t;
}

// ‖U‖ ≥ r4 evaluated at an energy scale·T (scale 2: the paper's figures, docs/model.md §9).
EventFunction theorem4EventAtScaledEnergy(const NoOverturnMonitor& monitor, double scale,
                                          const std::string& name) {
  return {
      name, [monitor, scale](double, const SimState& s, const Vec3& U) {
        return monitor.theorem4AtEnergy(scale * kineticEnergy(monitor.vehicle(), s.segment<3>(3))) -
               U.norm();
      }};
}

// First t in (0, t_max] where h(t) ≤ 0, by a scan at step dt and then bisection to 1e-9 s.
template <class H>
double firstRoot(H&& h, double t_max, double dt) {
  double lo = 0;
  REQUIRE(h(lo) > 0);
  double hi = dt;
  while (h(hi) > 0) {
    lo = hi;
    hi += dt;
    REQUIRE(hi <= t_max);
  }
  while (hi - lo > 1e-9) {
    const double mid = 0.5 * (lo + hi);
    (h(mid) > 0 ? lo : hi) = mid;
  }
  return hi;
}

// Along a run of the symmetric vehicle: the balls are nested (r4 ≤ r3 ≤ r2, each minimises f_i
// over a larger set of v), and inside the Theorem 2 ball every reaction is above ε.
void checkBallsAlongRun(const NoOverturnMonitor& monitor, const SimulationResult& sim) {
  for (std::size_t k = 0; k < sim.t.size(); ++k) {
    const Vec3 v = sim.states[k].segment<3>(3), U = sim.controls[k];
    const double r2 = monitor.theorem2(v), r3 = monitor.theorem3(v), r4 = monitor.theorem4(v);
    INFO("t = " << sim.t[k] << ": r2 " << r2 << ", r3 " << r3 << ", r4 " << r4);
    REQUIRE(r4 <= r3 + 1e-9);
    REQUIRE(r3 <= r2 + 1e-9);
    if (U.norm() < r2) REQUIRE(monitor.reactions(v, U).minCoeff() > monitor.margin());
  }
}

Scenario scenarioFromText(const std::string& text) {
  return scenarioFromJson(json::parse(text), OMNIPLAN_SOURCE_DIR, "scenario");
}

std::string errorOf(const std::string& text) {
  try {
    scenarioFromText(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kMinimal = R"({"name": "t", "vehicle": "maps/vehicles/paper_symmetric.json",
  "duration": 1, "control": {"type": "constant", "U": [1, 2, 3]}})";

std::string slurp(const fs::path& file) {
  return test::readText(file);
}

fs::path scratchPath(const std::string& stem) {
  static int counter = 0;
  return fs::temp_directory_path() / ("omniplan_scenario_" + stem + "_" +
                                      std::to_string(::getpid()) + "_" + std::to_string(counter++));
}

using test::runCli;

}  // namespace

TEST_CASE("Example I reproduces the paper's times", "[planner][scenario][paper]") {
  const Scenario s = loadScenario(kPaperDir + "example1.json");
  const NoOverturnMonitor monitor(s.vehicle, s.margin);
  const ScenarioResult r = runScenario(s, {theorem4EventAtScaledEnergy(monitor, 2.0, "ball4_2T")});

  // Reactions at rest under U = (−20, 30, −12) V (docs/model.md §9).
  const Vec3 N0 = monitor.reactions(Vec3::Zero(), r.simulation.controls.front());
  REQUIRE((N0 - Vec3(15.835, 10.958, 2.637)).cwiseAbs().maxCoeff() < 1e-3);

  const double n3 = eventTime(r, "N3_zero");
  REQUIRE(std::abs(n3 - 2.69) <= 0.01);
  REQUIRE(r.first_zero_wheel == 3);
  REQUIRE(r.first_zero_time == n3);
  REQUIRE(eventTime(r, "N3_margin") == n3);  // ε = 0
  const double ball3 = eventTime(r, "ball3");
  REQUIRE(std::abs(ball3 - 2.00) <= 0.03);
  // The sufficient conditions fail no later than the exact one.
  REQUIRE(eventTime(r, "ball2") <= n3);
  REQUIRE(ball3 <= eventTime(r, "ball2") + 1e-9);

  // Theorem 4 (docs/model.md §9, a known difference): with T = ½vᵀKv the crossing is later than the
  // paper's 0.4 s; with 2T it matches.
  const double ball4 = eventTime(r, "ball4");
  const auto ball4_2T = r.simulation.first_event_time.at(kNoOverturnEventCount);
  REQUIRE(ball4_2T.has_value());
  WARN("Example I: N3 = 0 at " << n3 << " s, ball3 left at " << ball3 << " s, ball2 at "
                               << eventTime(r, "ball2") << " s, ball4 (T) at " << ball4
                               << " s, ball4 (2T) at " << *ball4_2T << " s; paper 2.7 / 2 / 0.4");
  REQUIRE(std::abs(*ball4_2T - 0.4) < 0.05);
  REQUIRE(ball4 > *ball4_2T + 0.1);
  REQUIRE(ball4 < ball3);  // Theorem 4 knows least, so it fails first
  checkBallsAlongRun(monitor, r.simulation);
}

TEST_CASE("Example II reproduces the paper's times", "[planner][scenario][paper]") {
  const Scenario s = loadScenario(kPaperDir + "example2.json");
  const NoOverturnMonitor monitor(s.vehicle, s.margin);
  const ScenarioResult r = runScenario(s, {theorem4EventAtScaledEnergy(monitor, 2.0, "ball4_2T")});
  REQUIRE(r.first_zero_time.has_value());
  REQUIRE(std::abs(*r.first_zero_time - 8.24) <= 0.02);
  // Spec §9: with this numbering and v2, v3 > 0 wheel 3 lifts first (the paper says N2).
  REQUIRE(r.first_zero_wheel == 3);
  const double ball3 = eventTime(r, "ball3");
  REQUIRE(std::abs(ball3 - 7.5) <= 0.05);
  const double ball4 = eventTime(r, "ball4");
  const auto ball4_2T = r.simulation.first_event_time.at(kNoOverturnEventCount);
  REQUIRE(ball4_2T.has_value());
  WARN("Example II: wheel " << r.first_zero_wheel << " reaches 0 at " << *r.first_zero_time
                            << " s, ball3 left at " << ball3 << " s, ball2 at "
                            << eventTime(r, "ball2") << " s, ball4 (T) at " << ball4
                            << " s, ball4 (2T) at " << *ball4_2T << " s; paper N2 8.2 / 7.5 / 6");
  REQUIRE(std::abs(*ball4_2T - 6.0) < 0.1);
  REQUIRE(ball4 > *ball4_2T + 0.3);
  checkBallsAlongRun(monitor, r.simulation);

  // The vehicle really followed the circle: v = v_ref at the end, θ = 2π·(ε t²/2) turns.
  const double t_end = r.simulation.t.back();
  const double two_pi_eps = 2 * M_PI * 0.04;
  const Vec3 v_ref(0, two_pi_eps * t_end, two_pi_eps * s.vehicle->lambda() * t_end);
  REQUIRE((r.simulation.states.back().segment<3>(3) - v_ref).norm() < 1e-6);
  REQUIRE(r.simulation.states.back()(2) == Approx(0.5 * two_pi_eps * t_end * t_end).epsilon(1e-7));
}

TEST_CASE("Example II events agree with the symmetric closed forms on the reference motion",
          "[planner][scenario][paper]") {
  // Independent of the integrator: along v_ref(t) with U = inverse dynamics, the closed-form
  // N (docs/model.md §6), Corollary 3 and Corollary 4 give the crossing times by root finding.
  const Scenario s = loadScenario(kPaperDir + "example2.json");
  const VehicleParams& p = s.vehicle->params();
  const ScenarioResult r = runScenario(s);
  const double lambda = s.vehicle->lambda(), a = 2 * M_PI * 0.04;
  const Vec3 vdot_ref(0, a * 1.0, a * lambda);
  auto v_ref = [&](double t) { return Vec3(vdot_ref * t); };
  auto U_ref = [&](double t) { return inverseDynamics(*s.vehicle, v_ref(t), vdot_ref); };
  const double row_norm = symmetric::controlRowNorm(p);

  const double n3 = firstRoot(
      [&](double t) { return symmetric::reactions(p, v_ref(t), U_ref(t))(2); }, 9.0, 0.01);
  REQUIRE(std::abs(eventTime(r, "N3_zero") - n3) < 1e-4);
  const double b3 = firstRoot(
      [&](double t) {
        const Vec3 v = v_ref(t);
        return symmetric::theorem3WheelMinimum(p, std::hypot(v(0), v(1)), v(2) / lambda, 0.0) /
                   row_norm -
               U_ref(t).norm();
      },
      9.0, 0.01);
  REQUIRE(std::abs(eventTime(r, "ball3") - b3) < 1e-4);
  const double b4 = firstRoot(
      [&](double t) {
        const double T = kineticEnergy(*s.vehicle, v_ref(t));
        return symmetric::theorem4WheelMinimum(p, T, 0.0) / row_norm - U_ref(t).norm();
      },
      9.0, 0.01);
  REQUIRE(std::abs(eventTime(r, "ball4") - b4) < 1e-4);
}

TEST_CASE("Example II turning right lifts wheel 1 at the same time", "[planner][scenario][paper]") {
  Scenario s = loadScenario(kPaperDir + "example2.json");
  const ScenarioResult left = runScenario(s);
  s.control.clockwise = true;
  const ScenarioResult right = runScenario(s);
  REQUIRE(right.first_zero_wheel == 1);
  REQUIRE(std::abs(*right.first_zero_time - *left.first_zero_time) < 1e-5);
}

TEST_CASE("tracking gain does not change Example II", "[planner][scenario]") {
  Scenario s = loadScenario(kPaperDir + "example2.json");
  s.duration = 8.5;
  const ScenarioResult open_loop = runScenario(s);
  s.control.gain = 20.0;
  const ScenarioResult closed_loop = runScenario(s);
  for (std::size_t e = 0; e < kNoOverturnEventCount; ++e) {
    INFO("event " << noOverturnEventNames()[e]);
    REQUIRE(open_loop.events[e].has_value() == closed_loop.events[e].has_value());
    if (open_loop.events[e])
      REQUIRE(std::abs(*open_loop.events[e] - *closed_loop.events[e]) < 1e-5);
  }
}

TEST_CASE("a margin moves the margin events earlier", "[planner][scenario]") {
  Scenario s = loadScenario(kPaperDir + "example1.json");
  const ScenarioResult zero = runScenario(s);
  s.margin = 1.0;
  const ScenarioResult margin = runScenario(s);
  const double n3 = eventTime(margin, "N3_zero"), n3_margin = eventTime(margin, "N3_margin");
  REQUIRE(n3 == Approx(eventTime(zero, "N3_zero")).margin(1e-7));
  REQUIRE(n3_margin < n3 - 0.01);
  // At the located time N3 = ε; check on a re-simulation stopped there.
  SimulationOptions o;
  o.t_end = n3_margin;
  const auto re = simulate(*s.vehicle, s.initial, 0.0, scenarioControlLaw(s), {}, o);
  REQUIRE(reactions(*s.vehicle, re.states.back().segment<3>(3), re.controls.back())(2) ==
          Approx(1.0).margin(1e-5));
  // The balls shrink with ε.
  REQUIRE(eventTime(margin, "ball3") < eventTime(zero, "ball3"));
}

TEST_CASE("table and velocity-tracking scenarios", "[planner][scenario]") {
  SECTION("zero-order-hold table with an inline vehicle") {
    json j = json::parse(kMinimal);
    j["vehicle"] = json::parse(slurp(kVehicleFile));
    j["control"] = json::parse(R"({"type": "table", "interpolation": "zero_order_hold",
      "t": [0, 0.25, 0.5], "U": [[-20, 30, -12], [0, 0, 0], [10, 10, 10]]})");
    const Scenario s = scenarioFromJson(j, "/nonexistent", "scenario");
    REQUIRE(scenarioBreakpoints(s) == std::vector<double>{0, 0.25, 0.5});
    const ScenarioResult r = runScenario(s);
    REQUIRE(r.simulation.controls[25] == Vec3(0, 0, 0));
    REQUIRE(r.simulation.controls[24] == Vec3(-20, 30, -12));
    REQUIRE(r.simulation.controls.back() == Vec3(10, 10, 10));
  }
  SECTION("velocity profile") {
    json j = json::parse(kMinimal);
    j["duration"] = 2.0;
    j["control"] = json::parse(R"({"type": "velocity_tracking", "t": [0, 0.5, 1.5],
      "v": [[0, 0, 0], [0.4, 0.1, 0.2], [0.4, -0.3, 0.0]], "gain": 5})");
    const Scenario s = scenarioFromText(j.dump());
    const ScenarioResult r = runScenario(s);
    for (std::size_t k = 0; k < r.simulation.t.size(); ++k) {
      const double t = r.simulation.t[k];
      Vec3 ref;
      if (t <= 0.5)
        ref = Vec3(0.4, 0.1, 0.2) * (t / 0.5);
      else if (t <= 1.5)
        ref = Vec3(0.4, 0.1, 0.2) + (Vec3(0.4, -0.3, 0.0) - Vec3(0.4, 0.1, 0.2)) * (t - 0.5);
      else
        ref = Vec3(0.4, -0.3, 0.0);
      INFO("t = " << t);
      REQUIRE((r.simulation.states[k].segment<3>(3) - ref).norm() < 1e-7);
    }
  }
}

TEST_CASE("scenario errors name the field", "[planner][scenario]") {
  auto with = [](const std::string& pointer, const json& value) {
    json j = json::parse(kMinimal);
    j[json::json_pointer(pointer)] = value;
    return j.dump();
  };
  REQUIRE(errorOf(with("/control/U/1", "x")) == "scenario.control.U[1]: must be a number");
  REQUIRE(errorOf(with("/control/U", json::array({1, 2}))) ==
          "scenario.control.U: must have exactly 3 elements, has 2");
  REQUIRE(errorOf(with("/duration", -1)) == "scenario.duration: must be in (0, 10000] s");
  REQUIRE(errorOf(with("/durration", 3)).rfind("scenario.durration: unknown field", 0) == 0);
  REQUIRE(
      errorOf(with("/control/type", "spiral")).rfind("scenario.control.type: must be one of", 0) ==
      0);
  REQUIRE(errorOf(with("/margin", -0.5)).rfind("scenario.margin: must be in [0, m g / 3)", 0) == 0);
  REQUIRE(errorOf(with("/initial", json::parse(R"({"v": [0, "a", 0]})"))) ==
          "scenario.initial.v[1]: must be a number");
  REQUIRE(errorOf(with("/vehicle", "no/such/vehicle.json"))
              .rfind("scenario.vehicle: cannot read file", 0) == 0);
  json inline_vehicle = json::parse(slurp(kVehicleFile));
  inline_vehicle["mass"] = -3;
  REQUIRE(errorOf(with("/vehicle", inline_vehicle)) == "scenario.vehicle.mass: must be positive");
  REQUIRE(errorOf(with("/control", json::parse(R"({"type": "table", "interpolation": "linear",
    "t": [0, 1, 1], "U": [[0,0,0],[0,0,0],[0,0,0]]})"))) ==
          "scenario.control.t[2]: times must be strictly increasing");
  REQUIRE(errorOf(with("/control", json::parse(R"({"type": "table", "interpolation": "cubic",
    "t": [0], "U": [[0,0,0]]})")))
              .rfind("scenario.control.interpolation: must be", 0) == 0);
  REQUIRE(errorOf(with("/paper", json::parse(R"({"N4_zero": 1})")))
              .rfind("scenario.paper.N4_zero: unknown field", 0) == 0);
  REQUIRE(errorOf(with("/paper", json::parse(R"({"first_zero_wheel": 4})"))) ==
          "scenario.paper.first_zero_wheel: must be 1, 2 or 3");
  REQUIRE(errorOf(with("/integrator", json::parse(R"({"max_step": 0})"))) ==
          "scenario.integrator.max_step: must be in [1e-06, 10000] s");
  REQUIRE(errorOf(R"({"vehicle": "x"})") == "scenario.name: missing");
}

TEST_CASE("samples CSV", "[planner][scenario]") {
  Scenario s = loadScenario(kPaperDir + "example1.json");
  s.duration = 0.505;
  const ScenarioResult r = runScenario(s);
  const fs::path dir = scratchPath("csvdir");
  const fs::path file = dir / "sub" / "samples.csv";
  writeSamplesCsv(s, r, file.string());
  std::ifstream in(file);
  std::string header;
  std::getline(in, header);
  REQUIRE(header == "t,x,y,theta,v1,v2,v3,chi1,chi2,chi3,U1,U2,U3,N1,N2,N3,r2,r3,r4");
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<double> row;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) row.push_back(std::stod(cell));
    REQUIRE(row.size() == 19);
    rows.push_back(row);
  }
  REQUIRE(rows.size() == r.simulation.t.size());
  REQUIRE(rows.size() == 52);
  REQUIRE(rows.back()[0] == 0.505);
  const NoOverturnMonitor monitor(s.vehicle, 0.0);
  for (std::size_t k : {std::size_t(0), std::size_t(20), rows.size() - 1}) {
    const auto& row = rows[k];
    const Vec3 v(row[4], row[5], row[6]), U(row[10], row[11], row[12]);
    const Vec3 N = reactions(*s.vehicle, v, U);
    for (int i = 0; i < 3; ++i) REQUIRE(row[13 + i] == Approx(N(i)).epsilon(1e-9));
    REQUIRE(row[16] == Approx(theorem2Radius(*s.vehicle, v, 0.0)).epsilon(1e-9));
    REQUIRE(row[17] == Approx(monitor.theorem3(v)).epsilon(1e-9));
    REQUIRE(
        row[18] ==
        Approx(Theorem4Bound(*s.vehicle).radius(kineticEnergy(*s.vehicle, v), 0.0)).epsilon(1e-9));
  }
  // Only the CSV is left in the directory (no temporary file).
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(file.parent_path())) {
    (void)entry;
    ++files;
  }
  REQUIRE(files == 1);
  fs::remove_all(dir);
}

TEST_CASE("simulate CLI", "[planner][scenario][cli]") {
  const fs::path csv = scratchPath("cli") += ".csv";
  SECTION("--json on Example I") {
    const test::CliResult run =
        runCli("simulate '" + kPaperDir + "example1.json' --json --samples '" + csv.string() + "'");
    INFO(run.err);
    REQUIRE(run.exit_code == 0);
    const json j = json::parse(run.out);
    for (const auto& name : noOverturnEventNames()) REQUIRE(j.at("events").contains(name));
    REQUIRE(j["events"]["N1_zero"].is_null());
    REQUIRE(std::abs(j["events"]["N3_zero"].get<double>() - 2.69) < 0.01);
    REQUIRE(j["first_zero"]["wheel"] == 3);
    REQUIRE(j["samples"] == csv.string());
    REQUIRE(fs::exists(csv));
    fs::remove(csv);
  }
  SECTION("human output and overrides") {
    const test::CliResult run = runCli("simulate '" + kPaperDir +
                                       "example1.json' --duration 1 --margin 2 "
                                       "--samples '" +
                                       csv.string() + "'");
    REQUIRE(run.exit_code == 0);
    REQUIRE(run.out.find("margin eps = 2 N") != std::string::npos);
    REQUIRE(run.out.find("ball3") != std::string::npos);
    REQUIRE(run.out.find("(101 rows)") != std::string::npos);
    fs::remove(csv);
  }
  SECTION("a bad scenario: exit 1, one line") {
    const fs::path bad = scratchPath("bad") += ".json";
    json j = json::parse(kMinimal);
    j["vehicle"] = kVehicleFile;
    j["control"]["U"][1] = "thirty";
    std::ofstream(bad) << j.dump();
    const test::CliResult run =
        runCli("simulate '" + bad.string() + "' --samples '" + csv.string() + "'");
    REQUIRE(run.exit_code == 1);
    REQUIRE(run.err == "omniplan: scenario.control.U[1]: must be a number\n");
    REQUIRE_FALSE(fs::exists(csv));
    fs::remove(bad);
  }
  SECTION("a missing file") {
    const test::CliResult run = runCli("simulate /no/such/scenario.json");
    REQUIRE(run.exit_code == 1);
    REQUIRE(std::count(run.err.begin(), run.err.end(), '\n') == 1);
  }
  SECTION("a bad override") {
    const test::CliResult run = runCli(
        "simulate '" + kPaperDir + "example1.json' --duration -1 --samples '" + csv.string() + "'");
    REQUIRE(run.exit_code == 2);
    REQUIRE(run.err == "omniplan: --duration: must be in (0, 10000] s\n");
  }
}
