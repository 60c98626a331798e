// The map's "uncertainty" block (docs/robust.md §1): the robust variants of the shipped maps load
// with their block and round-trip; bad blocks are refused with one line naming the field, also
// when given as `plan --uncertainty` (withUncertainty).
#include <catch2/catch.hpp>

#include <filesystem>

#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"

using namespace omniplan;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
const std::string kMaps = std::string(OMNIPLAN_SOURCE_DIR) + "/maps";

std::string errorOf(const json& j) {
  try {
    mapFromJson(j, kMaps + "/robust");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST_CASE("every shipped map has a robust variant that loads with its block",
          "[map][uncertainty]") {
  int variants = 0;
  for (const auto& entry : fs::directory_iterator(kMaps)) {
    if (entry.path().extension() != ".json") continue;
    const fs::path robust = fs::path(kMaps) / "robust" / entry.path().filename();
    INFO(robust.string());
    REQUIRE(fs::is_regular_file(robust));
    const Map nominal = loadMap(entry.path().string());
    const Map map = loadMap(robust.string());
    REQUIRE(nominal.uncertainty.empty());
    REQUIRE(map.uncertainty.mass == 0.1);
    REQUIRE(map.uncertainty.com_offset == 0.01);
    REQUIRE(map.uncertainty.com_height == 0.02);
    REQUIRE(map.uncertainty.motor_c1 == 0.05);
    // The same problem otherwise.
    json a = mapToJson(nominal), b = mapToJson(map);
    REQUIRE(b.contains("uncertainty"));
    REQUIRE_FALSE(a.contains("uncertainty"));
    b.erase("uncertainty");
    a.erase("name");
    b.erase("name");
    a.erase("description");
    b.erase("description");
    REQUIRE(a == b);
    // Round trip.
    REQUIRE(toJson(mapFromJson(mapToJson(map), kMaps).uncertainty) == toJson(map.uncertainty));
    ++variants;
  }
  REQUIRE(variants >= 6);
}

TEST_CASE("bad uncertainty blocks in a map are refused with one line", "[map][uncertainty]") {
  const json base = json_fields::readFile(kMaps + "/robust/open_field.json", "map");
  auto with = [&](const char* key, json value) {
    json j = base;
    j["uncertainty"][key] = value;
    return j;
  };
  REQUIRE(errorOf(base) == "(no error)");
  REQUIRE(errorOf(with("mass", -0.1)) == "map.uncertainty.mass: must not be negative");
  REQUIRE(errorOf(with("com_height", 0.2)) ==
          "map.uncertainty.com_height: must be below the vehicle's com_height (0.2 m)");
  REQUIRE(errorOf(with("voltage_reserve", 40)) ==
          "map.uncertainty.voltage_reserve: must be below map.limits.voltage (40 V)");
  // A centre of mass that may leave the contact triangle: a vertex vehicle tips at rest.
  const std::string outside = errorOf(with("com_offset", 0.1));
  INFO(outside);
  REQUIRE(outside.rfind("map.uncertainty: the vehicle at box vertex ", 0) == 0);
  REQUIRE(outside.find("less than the reaction margin at rest") != std::string::npos);
  REQUIRE(outside.find('\n') == std::string::npos);
  REQUIRE(errorOf(with("reaction_reserve", -0.5)) ==
          "map.uncertainty.reaction_reserve: must not be negative");
  REQUIRE(errorOf(with("friction_reserve", -0.1)) ==
          "map.uncertainty.friction_reserve: must not be negative");
  // Without μ (open_field) a friction reserve has no effect; with μ it must stay below it.
  REQUIRE(errorOf(with("friction_reserve", 2.0)) == "(no error)");
  json corridor = json_fields::readFile(kMaps + "/robust/corridor.json", "map");
  corridor["uncertainty"]["friction_reserve"] = 1.0;
  REQUIRE(errorOf(corridor) ==
          "map.uncertainty.friction_reserve: must be below "
          "map.limits.friction (mu = 1)");
  corridor["uncertainty"]["friction_reserve"] = 0.1;
  corridor["uncertainty"]["reaction_reserve"] = 0.25;
  const Map reserved = mapFromJson(corridor, kMaps + "/robust");
  REQUIRE(reserved.uncertainty.friction_reserve == 0.1);
  REQUIRE(reserved.uncertainty.reaction_reserve == 0.25);
  REQUIRE(toJson(mapFromJson(mapToJson(reserved), kMaps).uncertainty) ==
          toJson(reserved.uncertainty));
  // Unset, they stay out of the file (today's files unchanged).
  REQUIRE_FALSE(
      toJson(loadMap(kMaps + "/robust/corridor.json").uncertainty).contains("reaction_reserve"));
  json not_object = base;
  not_object["uncertainty"] = 0.1;
  REQUIRE(errorOf(not_object) == "map.uncertainty: must be an object");

  // The same checks for an override.
  const Map nominal = loadMap(kMaps + "/open_field.json");
  ParameterUncertainty u;
  u.com_height = 0.3;
  try {
    withUncertainty(nominal, u, "--uncertainty");
    FAIL("accepted a com_height tolerance above h");
  } catch (const InputError& e) {
    REQUIRE(std::string(e.what()) ==
            "--uncertainty.com_height: must be below the vehicle's com_height (0.2 m)");
  }
  u.com_height = 0.02;
  REQUIRE(withUncertainty(nominal, u, "--uncertainty").uncertainty.com_height == 0.02);
}
