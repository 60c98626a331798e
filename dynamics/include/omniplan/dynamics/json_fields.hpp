#pragma once
// Checked access to JSON fields: every failure throws InputError naming the full field path.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "omniplan/dynamics/error.hpp"

namespace omniplan::json_fields {

using nlohmann::json;

// Path of a member: join("vehicle", "mass") == "vehicle.mass".
std::string join(const std::string& path, const std::string& key);
std::string index(const std::string& path, std::size_t i);

const json& member(const json& object, const std::string& path, const std::string& key);
bool has(const json& object, const std::string& key);
void requireObject(const json& value, const std::string& path);
void requireArray(const json& value, const std::string& path, std::size_t size);  // size 0: any
// The keys one kind of JSON object may have. Every loader declares its lists as named constants
// beside the code that reads the object (e.g. kVehicleKeys in vehicle_io.cpp, kMapLimitsKeys in
// map_io.cpp): a new key is added there, in the schema and in docs/formats.md.
using KeyList = std::vector<std::string>;
// Every key of `object` is one of `known` (a misspelt key would otherwise be ignored silently);
// else InputError("<path>.<key>", "unknown field (known: a, b, …)").
void requireKnownKeys(const json& object, const std::string& path, const KeyList& known);

double number(const json& value, const std::string& path);  // finite number
double positive(const json& value, const std::string& path);
double nonNegative(const json& value, const std::string& path);
std::string string(const json& value, const std::string& path);
bool boolean(const json& value, const std::string& path);

double memberNumber(const json& object, const std::string& path, const std::string& key);

// Reads and parses a JSON file; the path in errors is `what` (e.g. "vehicle").
json readFile(const std::string& filename, const std::string& what);
// Parses JSON text strictly: one value and nothing after it but white space, no NUL byte, no key
// twice in an object, every number finite. Errors name the field under `what`; `source` names
// the text in them (e.g. "'map.json'").
json parseText(const std::string& text, const std::string& what, const std::string& source);

}  // namespace omniplan::json_fields

#include "omniplan/dynamics/types.hpp"

namespace omniplan::json_fields {
// A 3-vector from a JSON array of 3 finite numbers.
Vec3 vec3(const json& value, const std::string& path);
json toJson(const Vec3& v);
json toJson(const Mat3& m);  // rows
}  // namespace omniplan::json_fields
