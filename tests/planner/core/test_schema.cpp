// The published JSON Schemas (maps/schema/map.schema.json, maps/schema/vehicle.schema.json)
// against the shipped files and the loaders: every key of every shipped map and vehicle is in the
// schema with the right type; every required key is required by the loader (removing it is refused,
// naming it) and every optional key is optional there, with the schema's default.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>

#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

using namespace omniplan;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string kMaps = std::string(OMNIPLAN_SOURCE_DIR) + "/maps";
// The schemas live in their own folder, so that maps/*.json (`omniplan bench maps/*.json`) and
// maps/vehicles/*.json are maps and vehicles only.
const std::string kSchemas = kMaps + "/schema";

// A small subset of JSON Schema 2020-12, enough for these two schemas: $ref (local and to the
// vehicle schema), oneOf, anyOf of "required" lists, type, const,
// properties/required/additionalProperties, items, minItems/maxItems,
// minimum/exclusiveMinimum/maximum, minLength.
class Checker {
 public:
  Checker()
      : map_(json_fields::readFile(kSchemas + "/map.schema.json", "schema")),
        vehicle_(json_fields::readFile(kSchemas + "/vehicle.schema.json", "schema")) {}
  const json& mapSchema() const { return map_; }
  const json& vehicleSchema() const { return vehicle_; }

  // Follows $ref; `doc` becomes the document the node belongs to.
  const json& resolve(const json& node, const json*& doc) const {
    if (!node.contains("$ref")) return node;
    const std::string ref = node["$ref"];
    if (ref == "vehicle.schema.json") {
      doc = &vehicle_;
      return vehicle_;
    }
    REQUIRE(ref.rfind("#/$defs/", 0) == 0);
    const std::string name = ref.substr(8);
    REQUIRE(doc->at("$defs").contains(name));
    return resolve(doc->at("$defs").at(name), doc);
  }

  // Errors of `value` against `node`, as "path: reason" lines.
  void check(const json& value, const json& node_in, const json* doc, const std::string& path,
             std::vector<std::string>& errors) const {
    const json& node = resolve(node_in, doc);
    if (node.contains("oneOf")) {
      std::vector<const json*> matches;
      for (const json& branch : node["oneOf"]) {
        std::vector<std::string> e;
        check(value, branch, doc, path, e);
        if (e.empty()) matches.push_back(&branch);
      }
      if (matches.size() != 1)
        errors.push_back(path + ": matches " + std::to_string(matches.size()) + " oneOf branches");
      if (!node.contains("properties")) return;  // beside properties (the motor forms): go on
    }
    if (node.contains("anyOf") && value.is_object()) {  // of "required" lists only
      bool any = false;
      for (const json& branch : node["anyOf"]) {
        bool all = true;
        for (const json& key : branch.at("required")) all = all && value.contains(key);
        any = any || all;
      }
      if (!any) errors.push_back(path + ": has none of the anyOf key sets");
    }
    if (node.contains("type") && !typeMatches(value, node["type"]))
      return errors.push_back(path + ": type " + std::string(value.type_name()) + " not " +
                              node["type"].dump());
    if (node.contains("const") && value != node["const"])
      return errors.push_back(path + ": must be " + node["const"].dump());
    if (value.is_number()) {
      const double x = value.get<double>();
      if (node.contains("minimum") && x < node["minimum"].get<double>())
        errors.push_back(path + ": below minimum");
      if (node.contains("exclusiveMinimum") && !(x > node["exclusiveMinimum"].get<double>()))
        errors.push_back(path + ": not above exclusiveMinimum");
      if (node.contains("maximum") && x > node["maximum"].get<double>())
        errors.push_back(path + ": above maximum");
    }
    if (value.is_string() && node.contains("minLength") &&
        value.get<std::string>().size() < node["minLength"].get<std::size_t>())
      errors.push_back(path + ": too short");
    if (value.is_object())
      for (const auto& key : node.value("required", json::array()))
        if (!value.contains(key.get<std::string>()))
          errors.push_back(path + ": missing required " + key.get<std::string>());
    if (value.is_object() && node.contains("properties")) {
      for (auto it = value.begin(); it != value.end(); ++it) {
        if (!node["properties"].contains(it.key())) {
          errors.push_back(path + "." + it.key() + ": not in the schema");
          continue;
        }
        check(it.value(), node["properties"][it.key()], doc, path + "." + it.key(), errors);
      }
    }
    if (value.is_array()) {
      if (node.contains("minItems") && value.size() < node["minItems"].get<std::size_t>())
        errors.push_back(path + ": too few items");
      if (node.contains("maxItems") && value.size() > node["maxItems"].get<std::size_t>())
        errors.push_back(path + ": too many items");
      if (node.contains("items"))
        for (std::size_t k = 0; k < value.size(); ++k)
          check(value[k], node["items"], doc, path + "[" + std::to_string(k) + "]", errors);
    }
  }

  std::vector<std::string> errorsOfMap(const json& value) const {
    std::vector<std::string> errors;
    check(value, map_, &map_, "map", errors);
    return errors;
  }
  std::vector<std::string> errorsOfVehicle(const json& value) const {
    std::vector<std::string> errors;
    check(value, vehicle_, &vehicle_, "vehicle", errors);
    return errors;
  }

 private:
  static bool typeMatches(const json& value, const json& type) {
    if (type.is_array()) {
      for (const json& t : type)
        if (typeMatches(value, t)) return true;
      return false;
    }
    const std::string t = type;
    if (t == "number") return value.is_number();
    if (t == "integer") return value.is_number_integer();
    if (t == "string") return value.is_string();
    if (t == "boolean") return value.is_boolean();
    if (t == "array") return value.is_array();
    if (t == "object") return value.is_object();
    if (t == "null") return value.is_null();
    FAIL("unknown schema type " << t);
    return false;
  }

  json map_, vehicle_;
};

// Every maps/*.json, as a shell glob takes them: no schema or other file is skipped.
std::vector<fs::path> jsonFilesIn(const std::string& dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == ".json")
      files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

// The loader's field path of a JSON pointer: /obstacles/0/radius → map.obstacles[0].radius.
std::string loaderPath(const json::json_pointer& pointer) {
  std::string path = "map";
  std::string s = pointer.to_string();
  std::size_t p = 1;
  while (p <= s.size() && p > 0) {
    const std::size_t q = s.find('/', p);
    const std::string token = s.substr(p, q == std::string::npos ? std::string::npos : q - p);
    path += !token.empty() && std::all_of(token.begin(), token.end(), ::isdigit) ? "[" + token + "]"
                                                                                 : "." + token;
    if (q == std::string::npos) break;
    p = q + 1;
  }
  return path;
}

// Whether `key` is required in `object` by the node's anyOf: it is in a branch, and no branch
// without it is met (bounds, unless there is an occupancy_grid).
bool requiredByAnyOf(const json& node, const json& object, const std::string& key) {
  // Beside properties, a oneOf of "required" lists (the vehicle's two motor forms) reads the same.
  const char* keyword = node.contains("anyOf") ? "anyOf" : "oneOf";
  if (!node.contains(keyword) || !node.contains("properties")) return false;
  bool in_a_branch = false;
  for (const json& branch : node[keyword]) {
    const json& keys = branch.at("required");
    if (std::find(keys.begin(), keys.end(), key) != keys.end()) {
      in_a_branch = true;
      continue;
    }
    bool all = true;
    for (const json& k : keys) all = all && object.contains(k);
    if (all) return false;
  }
  return in_a_branch;
}

// Every object in `value` with the schema node that describes it, by JSON pointer.
void objectsWithSchemas(
    const Checker& checker, const json& value, const json& node_in, const json* doc,
    const json::json_pointer& at,
    std::vector<std::tuple<json::json_pointer, const json*, const json*>>& out) {
  const json& node = checker.resolve(node_in, doc);
  if (node.contains("oneOf") && !node.contains("properties")) {
    for (const json& branch : node["oneOf"]) {
      std::vector<std::string> e;
      checker.check(value, branch, doc, "", e);
      if (e.empty()) return objectsWithSchemas(checker, value, branch, doc, at, out);
    }
    FAIL("no oneOf branch matches at " << at.to_string());
  }
  if (value.is_object() && node.contains("properties")) {
    out.emplace_back(at, &node, doc);
    for (auto it = value.begin(); it != value.end(); ++it)
      objectsWithSchemas(checker, it.value(), node["properties"][it.key()], doc, at / it.key(),
                         out);
  }
  if (value.is_array() && node.contains("items"))
    for (std::size_t k = 0; k < value.size(); ++k)
      objectsWithSchemas(checker, value[k], node["items"], doc, at / k, out);
}

}  // namespace

TEST_CASE("every shipped map and vehicle file is described by its schema", "[schema]") {
  const Checker checker;
  REQUIRE(checker.mapSchema()["$schema"] == "https://json-schema.org/draft/2020-12/schema");
  const std::vector<fs::path> maps = jsonFilesIn(kMaps);
  REQUIRE(maps.size() >= 6);
  for (const fs::path& file : maps) {
    const json j = json_fields::readFile(file.string(), "map");
    const auto errors = checker.errorsOfMap(j);
    INFO(file.filename().string() << ": " << (errors.empty() ? "" : errors.front()));
    REQUIRE(errors.empty());
  }
  const std::vector<fs::path> vehicles = jsonFilesIn(kMaps + "/vehicles");
  REQUIRE(vehicles.size() >= 2);
  for (const fs::path& file : vehicles) {
    const json j = json_fields::readFile(file.string(), "vehicle");
    const auto errors = checker.errorsOfVehicle(j);
    INFO(file.filename().string() << ": " << (errors.empty() ? "" : errors.front()));
    REQUIRE(errors.empty());
  }
  // The checker can fail: a key the schema does not know, and a wrong type.
  json j = json_fields::readFile(kMaps + "/slalom.json", "map");
  j["limits"]["frction"] = 1.0;
  REQUIRE(checker.errorsOfMap(j).size() == 1);
  j = json_fields::readFile(kMaps + "/slalom.json", "map");
  j["obstacles"][0]["type"] = "triangle";
  REQUIRE(!checker.errorsOfMap(j).empty());
}

// `omniplan bench maps/*.json` (and `omniplan plan` on any of them) takes every file the glob
// gives: each must be a map that loads, so no schema or other JSON may sit next to the maps.
TEST_CASE("every JSON file in maps is a map that loads, and the schemas are in maps/schema",
          "[schema]") {
  for (const fs::path& file : jsonFilesIn(kMaps)) {
    INFO(file.string());
    REQUIRE_NOTHROW(loadMap(file.string()));
  }
  const std::vector<fs::path> schemas = jsonFilesIn(kSchemas);
  REQUIRE(schemas.size() == 2);
  for (const fs::path& file : schemas) {
    INFO(file.string());
    REQUIRE_THROWS_AS(loadMap(file.string()), InputError);
  }
}

TEST_CASE("the schemas' required keys are exactly the loader's", "[schema]") {
  const Checker checker;
  // A map with every optional key present, every obstacle type and the vehicle inline.
  json full = json_fields::readFile(kMaps + "/slalom.json", "map");
  full["vehicle"] = json_fields::readFile(kMaps + "/vehicles/paper_symmetric.json", "vehicle");
  full["limits"]["friction"] = 1.0;
  REQUIRE(checker.errorsOfMap(full).empty());
  REQUIRE_NOTHROW(mapFromJson(full, kMaps));

  std::vector<std::tuple<json::json_pointer, const json*, const json*>> objects;
  objectsWithSchemas(checker, full, checker.mapSchema(), &checker.mapSchema(), json::json_pointer(),
                     objects);
  REQUIRE(objects.size() >=
          13);  // map, bounds, 4 obstacles, start, goal, limits, vehicle, 3 wheels
  int required_checked = 0, optional_checked = 0;
  for (const auto& [pointer, node, doc] : objects) {
    const json& object = full.at(pointer);
    REQUIRE(node->value("additionalProperties", true) == false);
    const json required = node->value("required", json::array());
    for (auto it = node->at("properties").begin(); it != node->at("properties").end(); ++it) {
      const std::string key = it.key();
      if (!object.contains(key)) continue;
      json without = full;
      without.at(pointer).erase(key);
      const std::string field = loaderPath(pointer / key);
      INFO("removing " << field);
      const bool is_required = std::find(required.begin(), required.end(), key) != required.end() ||
                               requiredByAnyOf(*node, object, key);
      if (is_required) {
        try {
          mapFromJson(without, kMaps);
          FAIL("loaded without the required " << field);
        } catch (const InputError& e) {
          REQUIRE(e.field() == field);
          REQUIRE(std::string(e.what()) == field + ": missing");
        }
        ++required_checked;
      } else {
        const Map map = mapFromJson(without, kMaps);
        // The loader's default is the schema's.
        const json* property_doc = doc;
        const json& property = checker.resolve(it.value(), property_doc);
        const json& declared = property.contains("default") ? property : it.value();
        if (declared.contains("default")) {
          INFO("default of " << field);
          REQUIRE(mapToJson(map).at(pointer / key) == declared["default"]);
        }
        ++optional_checked;
      }
    }
  }
  REQUIRE(required_checked >= 40);
  REQUIRE(optional_checked >= 6);  // description, obstacles, v, 2 tolerances, stop, friction
}

// The map here names its vehicle by file, so only the map's own objects are walked (the vehicle
// loader's unknown keys are tested in tests/dynamics/test_vehicle_io.cpp).
TEST_CASE("an unknown key in a map object is refused as the schema says", "[schema]") {
  const Checker checker;
  const json full = json_fields::readFile(kMaps + "/slalom.json", "map");
  std::vector<std::tuple<json::json_pointer, const json*, const json*>> objects;
  objectsWithSchemas(checker, full, checker.mapSchema(), &checker.mapSchema(), json::json_pointer(),
                     objects);
  for (const auto& entry : objects) {
    const json::json_pointer& pointer = std::get<0>(entry);
    json extended = full;
    extended.at(pointer)["unexpected_key"] = 1;
    const std::string field = loaderPath(pointer / "unexpected_key");
    INFO(field);
    try {
      mapFromJson(extended, kMaps);
      FAIL("accepted " << field);
    } catch (const InputError& e) {
      REQUIRE(e.field() == field);
    }
  }
}

TEST_CASE("the vehicle schema's ranges are the loader's", "[schema]") {
  const Checker checker;
  const json base = json_fields::readFile(kMaps + "/vehicles/paper_symmetric.json", "vehicle");
  const json& properties = checker.vehicleSchema()["properties"];
  int checked = 0;
  for (auto it = properties.begin(); it != properties.end(); ++it) {
    if (!it.value().contains("maximum")) continue;
    const double max = it.value()["maximum"].get<double>();
    const double min = it.value()["minimum"].get<double>();
    for (const double x : {min, max, max * 1.01, min > 0 ? min * 0.99 : -1.0}) {
      json j = base;
      j[it.key()] = x;
      const bool schema_ok = checker.errorsOfVehicle(j).empty();
      bool loads = true;
      try {
        vehicleFromJson(j);
      } catch (const InputError&) {
        loads = false;
      }
      INFO(it.key() << " = " << x);
      // The upper ends may still be refused by the loader for a derived reason (e.g. Σ), never
      // the other way round: what the schema refuses, the loader refuses.
      if (!schema_ok) CHECK_FALSE(loads);
      if (x == min || x == max) CHECK(schema_ok);
    }
    ++checked;
  }
  CHECK(checked == 11);
}
