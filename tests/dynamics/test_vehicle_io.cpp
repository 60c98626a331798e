// Vehicle files: every bad input gives one line "<field path>: <reason>" from the library
// (InputError) and from the CLI (exit 1, one line on stderr); the reference files are in
// tests/dynamics/data/, one problem per file.
#include <catch2/catch.hpp>
#include <fstream>
#include <string>

#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"
#include "test_support/run_cli.hpp"

using namespace omniplan;

namespace {

const std::string kData = OMNIPLAN_TEST_DATA_DIR;

struct BadFile {
  const char* file;     // in tests/dynamics/data/
  const char* message;  // the whole message, or its start when `prefix`
  bool prefix = false;
};

// Messages that contain the file name are compared by their start.
const BadFile kBadFiles[] = {
    {"does_not_exist.json", "vehicle: cannot read file '", true},
    {"malformed_json.json", "vehicle: malformed JSON in '", true},
    {"empty_file.json", "vehicle: malformed JSON in '", true},
    {"not_an_object.json", "vehicle: must be an object"},
    {"missing_mass.json", "vehicle.mass: missing"},
    {"missing_wheel_axle_angle.json", "vehicle.wheels[2].axle_angle: missing"},
    {"mass_is_string.json", "vehicle.mass: must be a number"},
    {"mass_is_null.json", "vehicle.mass: must be a number"},
    {"name_is_number.json", "vehicle.name: must be a string"},
    {"wheels_not_array.json", "vehicle.wheels: must be an array"},
    {"wheel_not_object.json", "vehicle.wheels[1]: must be an object"},
    {"mass_overflow.json", "vehicle.mass: must be finite (number overflow parsing '1e999')"},
    {"wheel_angle_overflow.json",
     "vehicle.wheels[2].position_angle: must be finite (number overflow parsing '-1e999')"},
    {"zero_mass.json", "vehicle.mass: must be positive"},
    {"negative_mass.json", "vehicle.mass: must be positive"},
    {"zero_com_height.json", "vehicle.com_height: must be positive"},
    {"negative_com_offset.json", "vehicle.com_offset: must not be negative"},
    {"zero_wheel_radius.json", "vehicle.wheel_radius: must be positive"},
    {"zero_yaw_inertia.json", "vehicle.yaw_inertia: must be positive"},
    {"negative_wheel_spin_inertia.json", "vehicle.wheel_spin_inertia: must be positive"},
    {"zero_motor_c1.json", "vehicle.motor_c1: must be positive"},
    {"negative_motor_c2.json", "vehicle.motor_c2: must not be negative"},
    {"zero_gravity.json", "vehicle.gravity: must be positive"},
    {"negative_footprint_radius.json", "vehicle.footprint_radius: must not be negative"},
    {"negative_wheel_distance.json", "vehicle.wheels[0].distance: must not be negative"},
    {"two_wheels.json", "vehicle.wheels: must list exactly 3 wheels, has 2"},
    {"four_wheels.json", "vehicle.wheels: must list exactly 3 wheels, has 4"},
    {"collinear_contacts.json",
     "vehicle.wheels: contact points are collinear (det A = 0): the reactions are undetermined"},
    {"singular_sigma.json", "vehicle.wheels: the kinematic matrix Sigma is singular", true},
    {"roller_angle_zero.json", "vehicle.wheels[1].roller_angle: sin(gamma) must not be 0"},
    {"roller_angle_pi.json", "vehicle.wheels[1].roller_angle: sin(gamma) must not be 0"},
};

void checkMessage(const std::string& got, const BadFile& bad) {
  INFO("message: " << got);
  CHECK(got.find('\n') == std::string::npos);
  if (bad.prefix)
    CHECK(got.rfind(bad.message, 0) == 0);
  else
    CHECK(got == bad.message);
}

}  // namespace

TEST_CASE("bad vehicle files: the library names the field in one line", "[dynamics][io]") {
  for (const BadFile& bad : kBadFiles) {
    INFO("file " << bad.file);
    std::string message;
    try {
      loadVehicle(kData + "/" + bad.file);
    } catch (const InputError& e) {
      message = e.what();
    }
    REQUIRE_FALSE(message.empty());
    checkMessage(message, bad);
  }
}

TEST_CASE("bad vehicle files: the CLI exits 1 with one line on stderr", "[dynamics][io][cli]") {
  for (const BadFile& bad : kBadFiles) {
    INFO("file " << bad.file);
    const test::CliResult r = test::runCli("vehicle '" + kData + "/" + bad.file + "'");
    CHECK(r.exit_code == 1);
    CHECK(r.out.empty());
    REQUIRE(!r.err.empty());
    CHECK(r.err.back() == '\n');
    const std::string prefix = "omniplan: ";
    REQUIRE(r.err.rfind(prefix, 0) == 0);
    checkMessage(r.err.substr(prefix.size(), r.err.size() - prefix.size() - 1), bad);
  }
}

TEST_CASE("field paths are re-rooted for a vehicle inside another document", "[dynamics][io]") {
  nlohmann::json j = vehicleParamsToJson(paperSymmetricParams());
  j["wheels"][1]["roller_angle"] = 0.0;
  try {
    vehicleFromJson(j, "map.vehicle");
    FAIL("accepted a roller angle with sin(gamma) = 0");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) == "map.vehicle.wheels[1].roller_angle: sin(gamma) must not be 0");
    CHECK(e.field() == "map.vehicle.wheels[1].roller_angle");
  }
  j = vehicleParamsToJson(paperSymmetricParams());
  j.erase("motor_c1");
  CHECK_THROWS_WITH(vehicleFromJson(j, "map.vehicle"), "map.vehicle.motor_c1: missing");
}

TEST_CASE("an unknown key in a vehicle or one of its wheels is refused at its field",
          "[dynamics][io]") {
  const nlohmann::json base = vehicleParamsToJson(paperSymmetricParams());
  REQUIRE_NOTHROW(vehicleFromJson(base, "map.vehicle"));
  nlohmann::json top = base;
  top["colour"] = "red";
  CHECK_THROWS_WITH(vehicleFromJson(top, "map.vehicle"),
                    Catch::StartsWith("map.vehicle.colour: unknown field (known: name, mass,"));
  for (int i = 0; i < 3; ++i) {
    nlohmann::json wheel = base;
    wheel["wheels"][i]["tyre"] = 1;
    CHECK_THROWS_WITH(vehicleFromJson(wheel, "vehicle"),
                      Catch::StartsWith("vehicle.wheels[" + std::to_string(i) +
                                        "].tyre: unknown field (known: distance,"));
  }
}

TEST_CASE("vehicle parameters survive a JSON round trip, shipped vehicles load", "[dynamics][io]") {
  const VehicleParams p = paperSymmetricParams();
  const VehicleParams q = vehicleParamsFromJson(vehicleParamsToJson(p));
  CHECK(q.name == p.name);
  CHECK(q.mass == p.mass);
  CHECK(q.motor_c2 == p.motor_c2);
  for (int i = 0; i < 3; ++i) {
    CHECK(q.wheels[i].position_angle == p.wheels[i].position_angle);
    CHECK(q.wheels[i].roller_angle == p.wheels[i].roller_angle);
  }
  const Vehicle from_file =
      loadVehicle(std::string(OMNIPLAN_SOURCE_DIR) + "/maps/vehicles/paper_symmetric.json");
  const Vehicle built(p);
  CHECK((from_file.AN() - built.AN()).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((from_file.CN() - built.CN()).cwiseAbs().maxCoeff() < 1e-12);
  const Vehicle mecanum =
      loadVehicle(std::string(OMNIPLAN_SOURCE_DIR) + "/maps/vehicles/paper_mecanum.json");
  CHECK(mecanum.staticMargin() > 0);
}

TEST_CASE("a centre of mass outside the support triangle loads with a negative static margin",
          "[dynamics][io]") {
  const std::string file = kData + "/com_outside_triangle.json";
  const Vehicle vehicle = loadVehicle(file);
  CHECK(vehicle.staticMargin() < 0);
  // The static reactions still balance the weight.
  CHECK(vehicle.staticReactions().sum() ==
        Approx(vehicle.params().mass * vehicle.params().gravity).epsilon(1e-12));

  const test::CliResult r = test::runCli("vehicle --json '" + file + "'");
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j.at("static_margin").get<double>() < 0);
  CHECK(j.at("statically_stable").get<bool>() == false);
  CHECK(j.at("static_margin").get<double>() == Approx(vehicle.staticMargin()).epsilon(1e-9));
}

TEST_CASE("a vehicle file with com_offset_xi loads and writes back the same", "[vehicle_io]") {
  nlohmann::json j = vehicleParamsToJson(paperSymmetricParams());
  j["com_offset_xi"] = 0.02;
  const VehicleParams p = vehicleParamsFromJson(j);
  CHECK(p.com_offset_xi == 0.02);
  CHECK(vehicleParamsToJson(p) == j);
  CHECK(Vehicle(p).contactXi()(1) == Approx(std::cos(M_PI / 2) * 0.15 - 0.02));
}
