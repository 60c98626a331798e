// sweepVehicles and its parts (planner/pipeline/include/omniplan/planner/vehicle_sweep.hpp):
// "NAME=LO:HI:N" parsing, parameters set in the vehicle JSON, rows in grid order that hold the
// metrics of the vehicle they name (checked against known properties and direct calls on a
// vehicle built from its parameters), invalid and unsolvable vehicles as rows, the same output
// for any number of threads, the CSV and JSON writers and one tiny plan.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"
#include "omniplan/planner/vehicle_sweep.hpp"
#include "omniplan/profile/circle_profile.hpp"
#include "omniplan/profile/straight_acceleration.hpp"

using namespace omniplan;
using nlohmann::json;

namespace {

json paperJson() {
  return vehicleParamsToJson(paperSymmetricParams());
}

// The InputError of `call`, which must be an option error naming --param.
template <class Call>
std::string paramError(Call call) {
  try {
    call();
  } catch (const InputError& e) {
    CHECK(e.kind() == InputError::Kind::kOption);
    CHECK(e.field() == "param");
    return e.reason();
  }
  FAIL("no InputError");
  return "";
}

SweepInput paperInput(std::vector<std::string> params) {
  SweepInput input;
  input.vehicle = paperJson();
  for (const std::string& p : params) input.parameters.push_back(parseSweepParameter(p));
  input.jobs = 1;
  return input;
}

// RFC 4180 lines: fields split at commas outside quotes, "" inside quotes a quote.
std::vector<std::vector<std::string>> csvLines(const std::string& text) {
  std::vector<std::vector<std::string>> lines(1, std::vector<std::string>(1));
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted && c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
      lines.back().back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (!quoted && c == ',') {
      lines.back().emplace_back();
    } else if (!quoted && c == '\n') {
      lines.emplace_back(1);
    } else {
      lines.back().back() += c;
    }
  }
  lines.pop_back();  // after the last line break
  return lines;
}

}  // namespace

TEST_CASE("sweep parameters: NAME=LO:HI:N and its values", "[sweep]") {
  const SweepParameter p = parseSweepParameter("wheels.distance=0.1:0.25:4");
  CHECK(p.name == "wheels.distance");
  const std::vector<double> v = p.values();
  REQUIRE(v.size() == 4);
  CHECK(v.front() == 0.1);
  CHECK(v.back() == 0.25);  // exactly HI
  for (int k = 1; k < 4; ++k) CHECK(v[k] - v[k - 1] == Approx(0.05).epsilon(1e-12));
  CHECK(parseSweepParameter("mass=2.5:2.5:1").values() == std::vector<double>{2.5});
  // Inside values to 15 digits: 0.15 / 3 is 0.05 here, 0.049999999999999996 in binary.
  CHECK(parseSweepParameter("com_offset=0:0.15:4").values() ==
        std::vector<double>{0, 0.05, 0.1, 0.15});
  for (const char* bad : {"mass", "mass=1:2", "=1:2:3", "mass=a:2:3", "mass=1:2:0", "mass=1:2:1.5",
                          "mass=1:2:-3", "mass=1:2:3:4", "mass=nan:2:3", "mass=1e999:2:3",
                          "mass=1:2:1", "mass=2:1:3", "mass=1:1:3", "mass=1:2:100001"}) {
    INFO(bad);
    CHECK(paramError([&] { parseSweepParameter(bad); }).find('\'') != std::string::npos);
  }
}

TEST_CASE("sweep parameters are set in the vehicle JSON, the loader's checks apply", "[sweep]") {
  json vehicle = paperJson();
  setVehicleParameter(vehicle, "wheels.distance", 0.2);
  setVehicleParameter(vehicle, "wheels[1].roller_angle", 1.2);
  setVehicleParameter(vehicle, "mass", 4);
  const VehicleParams p = vehicleFromJson(vehicle).params();
  CHECK(p.mass == 4);
  for (int i = 0; i < 3; ++i) {
    CHECK(p.wheels[i].distance == 0.2);
    CHECK(p.wheels[i].roller_angle ==
          (i == 1 ? 1.2 : paperSymmetricParams().wheels[i].roller_angle));
  }
  setVehicleParameter(vehicle, "mass", -1);
  CHECK_THROWS_WITH(vehicleFromJson(vehicle), "vehicle.mass: must be positive");

  const std::vector<std::string> names = vehicleParameterNames(paperJson());
  for (const char* name :
       {"mass", "com_height", "gravity", "wheels.distance", "wheels[2].axle_angle"})
    CHECK(std::count(names.begin(), names.end(), name) == 1);
  CHECK(std::count(names.begin(), names.end(), "name") == 0);  // a string, not a number
  for (const char* bad : {"colour", "name", "wheels", "wheels[3].distance", "wheels.colour",
                          "wheels[1]distance", "mass.x"}) {
    INFO(bad);
    json copy = paperJson();
    const std::string reason = paramError([&] { setVehicleParameter(copy, bad, 1.0); });
    CHECK(reason.find(std::string("'") + bad + "'") != std::string::npos);
    CHECK(reason.find("known: ") != std::string::npos);
    CHECK(reason.find("mass") != std::string::npos);
    CHECK(copy == paperJson());  // untouched
  }
  json copy = paperJson();
  CHECK(paramError([&] {
          setVehicleParameter(copy, "motor.gear_ratio", 20);
        }).find("no motor block") != std::string::npos);
  CHECK(vehicleParameterUnit("wheels[1].distance") == "m");
  CHECK(vehicleParameterUnit("mass") == "kg");
}

TEST_CASE("a sweep's rows hold the metrics of the vehicle they name, in grid order", "[sweep]") {
  SweepInput input = paperInput({"mass=2:4:3", "com_height=0.1:0.3:2"});
  input.limits.reaction_margin = 0.5;
  const SweepResult r = sweepVehicles(input);
  REQUIRE(r.rows.size() == 6);
  CHECK(!r.with_plan);
  for (std::size_t k = 0; k < 6; ++k) {
    const SweepRow& row = r.rows[k];
    INFO("row " << k);
    const double mass = 2.0 + static_cast<double>(k / 2), height = k % 2 ? 0.3 : 0.1;
    REQUIRE(row.parameters.size() == 2);
    CHECK(row.parameters[0] == mass);
    CHECK(row.parameters[1] == Approx(height).epsilon(1e-15));
    REQUIRE(row.status == SweepStatus::kOk);
    CHECK(row.reason.empty());
    // S over the centre of the symmetric vehicle: each wheel carries m g / 3 at rest.
    CHECK(*row.static_margin == Approx(mass * 9.81 / 3 - 0.5).epsilon(1e-12));
    VehicleParams params = paperSymmetricParams();
    params.mass = mass;
    params.com_height = row.parameters[1];
    const Vehicle vehicle(params);
    // Theorem 2 at rest: min_i (d_i g − ε) / ‖c_i‖.
    double r2 = INFINITY;
    for (int i = 0; i < 3; ++i)
      r2 = std::min(r2, (vehicle.DN()(i) * 9.81 - 0.5) / vehicle.CNRowNorms()(i));
    CHECK(*row.theorem2_radius == Approx(r2).epsilon(1e-12));
    CircleSpec circle;  // 1 m, tangent, counterclockwise
    CHECK(*row.circle_top_speed ==
          Approx(analyzeCircle(vehicle, circle, input.limits).max_steady_rate));
    CHECK(*row.circle_lap_time == Approx(minimumLapTime(vehicle, circle, input.limits, 1.0)));
    CHECK(*row.max_straight_acceleration > 0);
    CHECK(!row.plan_duration);
  }
  // A heavier vehicle with the same motors accelerates less (the voltage binds at 24 V).
  CHECK(*r.rows[0].max_straight_acceleration > *r.rows[4].max_straight_acceleration);
}

TEST_CASE("invalid and unsolvable vehicles are rows with their reasons", "[sweep]") {
  // mass -1, 0: invalid; com_offset 0.2 m puts S outside the triangle (δ/2 = 0.075 m).
  const SweepResult r = sweepVehicles(paperInput({"mass=-1:1:3", "com_offset=0:0.2:2"}));
  REQUIRE(r.rows.size() == 6);
  for (std::size_t k : {0, 1, 2, 3}) {
    CHECK(r.rows[k].status == SweepStatus::kInvalid);
    CHECK(r.rows[k].reason == "vehicle.mass: must be positive");
    CHECK(!r.rows[k].static_margin);
  }
  CHECK(r.rows[4].status == SweepStatus::kOk);
  const SweepRow& outside = r.rows[5];
  CHECK(outside.status == SweepStatus::kNoSolution);
  CHECK(*outside.static_margin < 0);  // still a value: how far it is from standing
  CHECK(outside.theorem2_radius);
  CHECK(!outside.max_straight_acceleration);
  CHECK(!outside.circle_top_speed);
  CHECK(outside.reason.find("max_straight_acceleration: ") != std::string::npos);
  CHECK(outside.reason.find("cannot stand") != std::string::npos);
  CHECK(outside.reason.find("; circle_top_speed: ") != std::string::npos);
}

TEST_CASE("a sweep's output does not depend on the number of threads", "[sweep]") {
  SweepInput input = paperInput({"com_height=0.05:0.5:4", "wheels.distance=0.05:0.25:4"});
  input.velocity = Vec3(0.3, -0.2, 0.1);
  input.limits.friction = 0.8;
  const SweepResult serial = sweepVehicles(input);
  std::vector<std::size_t> calls;
  input.jobs = 3;
  const SweepResult parallel = sweepVehicles(input, [&](std::size_t done, std::size_t total) {
    CHECK(total == 16);
    calls.push_back(done);
  });
  CHECK(sweepCsv(parallel) == sweepCsv(serial));
  CHECK(sweepJson(parallel, input).dump() == sweepJson(serial, input).dump());
  CHECK(sweepTable(parallel) == sweepTable(serial));
  std::vector<std::size_t> expected(16);
  for (std::size_t k = 0; k < 16; ++k) expected[k] = k + 1;
  CHECK(calls == expected);  // one call at a time, done counting up to the total
}

TEST_CASE("the sweep's CSV and JSON", "[sweep]") {
  SweepInput input = paperInput({"com_offset=0:0.2:3"});
  const SweepResult r = sweepVehicles(input);
  const auto lines = csvLines(sweepCsv(r));
  REQUIRE(lines.size() == 4);
  CHECK(lines[0] == std::vector<std::string>{"com_offset", "static_margin", "theorem2_radius",
                                             "max_straight_acceleration", "circle_top_speed",
                                             "circle_lap_time", "status", "reason"});
  for (std::size_t k = 1; k < 4; ++k) {
    REQUIRE(lines[k].size() == 8);
    CHECK(std::stod(lines[k][0]) == r.rows[k - 1].parameters[0]);  // round trip, digit for digit
    CHECK(std::stod(lines[k][1]) == *r.rows[k - 1].static_margin);
  }
  CHECK(lines[3][6] == "no solution");
  CHECK(lines[3][3].empty());              // no value: an empty field
  CHECK(lines[3][7] == r.rows[2].reason);  // quoted: it holds commas
  CHECK(r.rows[2].reason.find(',') != std::string::npos);

  const json j = sweepJson(r, input);
  REQUIRE(j.at("rows").size() == 3);
  CHECK(j.at("parameters").at(0).at("name") == "com_offset");
  CHECK(j.at("parameters").at(0).at("unit") == "m");
  CHECK(j.at("options").at("voltage") == 24.0);
  CHECK(j.at("options").at("map").is_null());
  const json& last = j.at("rows").at(2);
  CHECK(last.at("com_offset") == 0.2);
  CHECK(last.at("max_straight_acceleration").is_null());
  CHECK(last.at("static_margin").is_number());
  CHECK(last.at("status") == "no solution");
  std::set<std::string> keys;
  for (const auto& [key, value] : last.items()) keys.insert(key);
  std::set<std::string> columns(lines[0].begin(), lines[0].end());
  CHECK(keys == columns);  // the CSV's columns, the same names
}

TEST_CASE("motor.<key> sweeps the motor block: c1, c2 and the spin inertia follow", "[sweep]") {
  const Vehicle robotino =
      loadVehicle(std::string(OMNIPLAN_SOURCE_DIR) + "/maps/vehicles/robotino2.json");
  REQUIRE(robotino.motor());
  SweepInput input;
  input.vehicle = vehicleParamsToJson(robotino.givenParams());  // the block, as the file has it
  input.parameters = {parseSweepParameter("motor.gear_ratio=8:32:4")};
  input.limits.reaction_margin = 1;
  input.jobs = 2;
  const std::vector<std::string> names = vehicleParameterNames(input.vehicle);
  CHECK(std::count(names.begin(), names.end(), "motor.gear_ratio") == 1);
  CHECK(std::count(names.begin(), names.end(), "motor_c1") == 0);  // derived, not in the file
  const SweepResult r = sweepVehicles(input);
  REQUIRE(r.rows.size() == 4);
  for (const SweepRow& row : r.rows) {
    const double n = row.parameters[0];
    INFO("gear ratio " << n);
    REQUIRE(row.status == SweepStatus::kOk);
    // The same vehicle with its constants from docs/model.md §13 by hand: c1 = η n k_t / R_a,
    // c2 = η n² (k_t k_e / R_a + b), λ² + n² J.
    const MotorDatasheet& m = *robotino.motor();
    VehicleParams p = robotino.givenParams();
    p.motor.reset();
    p.motor_c1 = m.gear_efficiency * n * m.torque_constant / m.resistance;
    p.motor_c2 = m.gear_efficiency * n * n *
                 (m.torque_constant * m.back_emf_constant / m.resistance + m.viscous_friction);
    p.wheel_spin_inertia += n * n * m.rotor_inertia;
    const Vehicle by_hand(p);
    CHECK(*row.theorem2_radius ==
          Approx(theorem2Radius(by_hand, Vec3::Zero(), 1.0)).epsilon(1e-12));
    CHECK(*row.max_straight_acceleration ==
          Approx(maxStraightAcceleration(by_hand, input.limits).max_acceleration).epsilon(1e-12));
    CHECK(*row.circle_lap_time ==
          Approx(minimumLapTime(by_hand, CircleSpec{}, input.limits, 1.0)).epsilon(1e-12));
  }
  // More gear is more wheel torque per volt (c1 ∝ n): fewer volts unload a wheel, r2 shrinks.
  CHECK(*r.rows[0].theorem2_radius > *r.rows[3].theorem2_radius);
}

TEST_CASE("a sweep with a map plans with each vehicle under the map's limits", "[sweep]") {
  SweepInput input = paperInput({"footprint_radius=0.1:0.6:2"});
  input.map = loadMap(std::string(OMNIPLAN_TEST_DATA_DIR) + "/kinodynamic/tiny.json");
  input.plan.time_limit = 5;
  input.plan.routes = 1;
  input.plan.geometric_routes = 0;
  input.plan.intervals = 30;
  input.plan.nodes_from_route = false;
  const SweepResult r = sweepVehicles(input);
  REQUIRE(r.with_plan);
  REQUIRE(r.rows.size() == 2);
  INFO(r.rows[0].reason);
  REQUIRE(r.rows[0].status == SweepStatus::kOk);
  CHECK(*r.rows[0].plan_duration > 0);
  // A footprint of 0.6 m does not fit between the start and the bounds (y = ±1, 0.5 m to x = 0).
  const SweepRow& wide = r.rows[1];
  CHECK(wide.status == SweepStatus::kNoSolution);
  CHECK(!wide.plan_duration);
  CHECK(wide.circle_lap_time);
  CHECK(wide.reason.rfind("plan_duration: map.start: footprint", 0) == 0);
  CHECK(sweepCsv(r).rfind("footprint_radius,static_margin,theorem2_radius,"
                          "max_straight_acceleration,circle_top_speed,circle_lap_time,"
                          "plan_duration,status,reason\n",
                          0) == 0);
}

TEST_CASE("a sweep's input is checked before any work", "[sweep]") {
  SweepInput input = paperInput({"mass=1:2:2"});
  input.parameters.push_back(input.parameters[0]);
  CHECK(paramError([&] { sweepVehicles(input); }).find("twice") != std::string::npos);
  input = paperInput({"mass=1:2:2", "com_height=0.1:0.2:2", "gravity=9:10:2"});
  CHECK(paramError([&] { sweepVehicles(input); }).find("one or two") != std::string::npos);
  input = paperInput({"mass=1:2:400", "com_height=0.1:0.2:400"});
  CHECK(paramError([&] { sweepVehicles(input); }).find("160000 vehicles") != std::string::npos);
  input = paperInput({"mass=1:2:2"});
  input.limits.voltage_limit = INFINITY;
  CHECK_THROWS_AS(sweepVehicles(input), InputError);
  input.limits.voltage_limit = 24;
  input.limits.reaction_margin = 9.81;  // m g / 3 of the base vehicle
  CHECK_THROWS_AS(sweepVehicles(input), InputError);
}
