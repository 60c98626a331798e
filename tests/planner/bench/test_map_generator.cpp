// omniplan generate's maps: deterministic per seed, every one solvable by a search that can say
// no, nothing written when the set cannot be made.
#include <catch2/catch.hpp>
#include <filesystem>
#include <set>

#include "omniplan/bench/map_generator.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/planner/geometric_routes.hpp"
#include "test_support/run_cli.hpp"

namespace fs = std::filesystem;
using namespace omniplan;
using namespace omniplan::bench;
using omniplan::test::readText;
using omniplan::test::temporaryPath;

namespace {

struct TempDir {
  fs::path path = temporaryPath("generate", "");
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

GeneratorOptions options(MapFamily family, int count, std::uint64_t seed, const fs::path& out) {
  GeneratorOptions o;
  o.family = family;
  o.count = count;
  o.seed = seed;
  o.out = out.string();
  o.vehicle_file = std::string(OMNIPLAN_SOURCE_DIR) + "/maps/vehicles/paper_symmetric.json";
  return o;
}

std::set<std::string> filesIn(const fs::path& folder) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder))
    names.insert(entry.path().filename().string());
  return names;
}

}  // namespace

TEST_CASE("generated maps: the same seed gives the same files, map k does not depend on N",
          "[bench][generate]") {
  for (const MapFamily family : {MapFamily::Cylinders, MapFamily::Boxes, MapFamily::Rooms}) {
    INFO(mapFamilyName(family));
    TempDir a, b, c;
    const auto three = generateMaps(options(family, 3, 5, a.path));
    const auto two = generateMaps(options(family, 2, 5, b.path));
    generateMaps(options(family, 2, 6, c.path));
    REQUIRE(three.size() == 3);
    for (std::size_t k = 0; k < two.size(); ++k)
      for (const std::string& file : two[k].files)
        CHECK(readText(a.path / file) == readText(b.path / file));
    // Another seed, other maps.
    CHECK(readText(a.path / two[0].files[0]) != readText(c.path / two[0].files[0]));
    CHECK(readText(a.path / three[0].files[0]) != readText(a.path / three[1].files[0]));
  }
}

TEST_CASE("generated maps load, keep their footprint passage, and name their files",
          "[bench][generate]") {
  for (const MapFamily family : {MapFamily::Cylinders, MapFamily::Boxes, MapFamily::Rooms}) {
    INFO(mapFamilyName(family));
    TempDir dir;
    const auto o = options(family, 4, 11, dir.path);
    const auto maps = generateMaps(o);
    std::set<std::string> expected;
    for (const GeneratedMap& m : maps) {
      INFO(m.name);
      CHECK(mapFamilyOf(m.name) == mapFamilyName(family));
      expected.insert(m.files.begin(), m.files.end());
      CHECK(m.files.size() == (family == MapFamily::Rooms ? 3u : 1u));
      const Map map = loadMap((dir.path / m.files.front()).string());
      CHECK(map.name == m.name);
      CHECK(map.grid.has_value() == (family == MapFamily::Rooms));
      const auto path = footprintLatticePath(map, o.clearance, o.check_step);
      REQUIRE(path.size() >= 2);
      // Every point of the passage keeps the clearance, checked on the loaded map.
      const ClearanceCondition clearance = clearanceCondition(map);
      for (std::size_t k = 1; k + 1 < path.size(); ++k)
        CHECK(clearance.value(path[k]).value >= o.clearance);
      CHECK(m.path_length >= m.straight_distance - 1e-9);
      CHECK(m.obstacles > 0);
    }
    CHECK(filesIn(dir.path) == expected);  // no staging folder or stray file left
  }
}

TEST_CASE("the solvability check says no when a wall of cylinders closes the way",
          "[bench][generate]") {
  const std::string vehicle =
      std::string(OMNIPLAN_SOURCE_DIR) + "/maps/vehicles/paper_symmetric.json";
  nlohmann::json j = {{"name", "wall"},
                      {"vehicle", vehicle},
                      {"bounds", {{"x", {0, 4}}, {"y", {0, 2}}}},
                      {"obstacles", nlohmann::json::array()},
                      {"start", {{"x", 0.5}, {"y", 1}, {"theta", 0}, {"v", {0, 0, 0}}}},
                      {"goal", {{"x", 3.5}, {"y", 1}, {"theta", 0}}},
                      {"limits", {{"voltage", 24}, {"reaction_margin", 1.0}}}};
  // Cylinders of radius 0.2 every 0.5 m across x = 2: gaps of 0.1 m, the footprint's is 0.4 m.
  for (double y = 0.25; y < 2; y += 0.5)
    j["obstacles"].push_back({{"type", "circle"}, {"center", {2.0, y}}, {"radius", 0.2}});
  CHECK(footprintLatticePath(mapFromJson(j, "."), 0.05, 0.05).empty());
  // A 0.6 m gap: footprint clearance 0.1 m in its middle, ~0.076 m at the nearest lattice
  // points, which must keep clearance + step √2/2 for their edges to keep the clearance.
  j["obstacles"].erase(1);
  CHECK(footprintLatticePath(mapFromJson(j, "."), 0.02, 0.05).size() >= 2);
  CHECK(footprintLatticePath(mapFromJson(j, "."), 0.05, 0.05).empty());
  CHECK(footprintLatticePath(mapFromJson(j, "."), 0.12, 0.05).empty());
}

TEST_CASE("generate: a set that cannot be made leaves nothing, bad options name themselves",
          "[bench][generate]") {
  TempDir dir;
  auto o = options(MapFamily::Cylinders, 3, 1, dir.path);
  o.clearance = 1.0;  // no passage is 2.4 m wide
  o.max_attempts = 3;
  CHECK_THROWS_WITH(generateMaps(o), Catch::Contains("no candidate of 3 was solvable"));
  CHECK(filesIn(dir.path).empty());

  auto field = [&](GeneratorOptions bad) {
    try {
      generateMaps(bad);
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("no error");
  };
  auto bad = options(MapFamily::Boxes, 0, 1, dir.path);
  CHECK(field(bad) == "count");
  bad.count = 1;
  bad.clearance = -0.1;
  CHECK(field(bad) == "clearance");
  bad.clearance = 0.05;
  bad.out = (dir.path / "file").string();
  std::ofstream(bad.out) << "x";
  CHECK(field(bad) == "out");
  CHECK_THROWS_WITH(parseMapFamily("caves"), Catch::Contains("cylinders, boxes, rooms"));
}

TEST_CASE("a map's family is its name without a trailing _<digits>", "[bench][generate]") {
  CHECK(mapFamilyOf("cylinders_017") == "cylinders");
  CHECK(mapFamilyOf("rooms_1") == "rooms");
  CHECK(mapFamilyOf("depot_racks") == "depot_racks");
  CHECK(mapFamilyOf("corridor") == "corridor");
  CHECK(mapFamilyOf("a_b_12") == "a_b");
  CHECK(mapFamilyOf("_12") == "_12");
  CHECK(mapFamilyOf("x_") == "x_");
}
