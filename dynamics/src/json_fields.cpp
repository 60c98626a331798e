#include "omniplan/dynamics/json_fields.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace omniplan::json_fields {

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

bool has(const json& object, const std::string& key) {
  return object.is_object() && object.contains(key);
}

void requireObject(const json& value, const std::string& path) {
  if (!value.is_object()) throw InputError(path, "must be an object");
}

void requireArray(const json& value, const std::string& path, std::size_t size) {
  if (!value.is_array()) throw InputError(path, "must be an array");
  if (size != 0 && value.size() != size)
    throw InputError(path, "must have exactly " + std::to_string(size) + " elements, has " +
                               std::to_string(value.size()));
}

void requireKnownKeys(const json& object, const std::string& path, const KeyList& known) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    if (std::find(known.begin(), known.end(), it.key()) != known.end()) continue;
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    throw InputError(join(path, it.key()), "unknown field (known: " + list + ")");
  }
}

const json& member(const json& object, const std::string& path, const std::string& key) {
  requireObject(object, path);
  auto it = object.find(key);
  if (it == object.end()) throw InputError(join(path, key), "missing");
  return *it;
}

double number(const json& value, const std::string& path) {
  if (!value.is_number()) throw InputError(path, "must be a number");
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw InputError(path, "must be finite");
  return x;
}

double positive(const json& value, const std::string& path) {
  const double x = number(value, path);
  if (!(x > 0)) throw InputError(path, "must be positive");
  return x;
}

double nonNegative(const json& value, const std::string& path) {
  const double x = number(value, path);
  if (x < 0) throw InputError(path, "must not be negative");
  return x;
}

std::string string(const json& value, const std::string& path) {
  if (!value.is_string()) throw InputError(path, "must be a string");
  return value.get<std::string>();
}

bool boolean(const json& value, const std::string& path) {
  if (!value.is_boolean()) throw InputError(path, "must be true or false");
  return value.get<bool>();
}

double memberNumber(const json& object, const std::string& path, const std::string& key) {
  return number(member(object, path, key), join(path, key));
}

namespace {
// nlohmann's message is "[json.exception.parse_error.101] parse error at line 1, ...".
std::string withoutExceptionId(const std::string& msg) {
  const auto pos = msg.find("] ");
  return pos == std::string::npos ? msg : msg.substr(pos + 2);
}
}  // namespace

json readFile(const std::string& filename, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(filename, ec))
    throw InputError(what, "'" + filename + "' is a folder, not a file");
  std::ifstream in(filename, std::ios::binary);
  if (!in) throw InputError(what, "cannot read file '" + filename + "'");
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(what, "cannot read file '" + filename + "'");
  return parseText(buffer.str(), what, "'" + filename + "'");
}

json parseText(const std::string& text, const std::string& what, const std::string& source) {
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    throw InputError(
        what, "malformed JSON in " + source + ": a NUL byte at offset " + std::to_string(nul));
  // The parser's position as a field path, so that a number too large for a double (JSON's only
  // way to write a non-finite number, e.g. 1e999) and a repeated key are reported at their field.
  struct Frame {
    bool array;
    std::string key;
    std::size_t index;
    std::vector<std::string> keys;  // an object's keys so far (a repeated key is refused)
  };
  std::vector<Frame> frames;
  const auto fieldPath = [&frames, &what] {
    std::string field = what;
    for (const Frame& f : frames) field = f.array ? index(field, f.index) : join(field, f.key);
    return field;
  };
  const auto track = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        frames.push_back({false, "", 0, {}});
        break;
      case json::parse_event_t::array_start:
        frames.push_back({true, "", 0, {}});
        break;
      case json::parse_event_t::key: {
        Frame& f = frames.back();
        f.key = parsed.get<std::string>();
        for (const std::string& k : f.keys)
          if (k == f.key) throw InputError(fieldPath(), "repeated key (each key may appear once)");
        f.keys.push_back(f.key);
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames.pop_back();
        [[fallthrough]];
      case json::parse_event_t::value:
        if (!frames.empty() && frames.back().array) ++frames.back().index;
        break;
    }
    return true;
  };
  try {
    return json::parse(text, track);
  } catch (const json::parse_error& e) {
    throw InputError(what, "malformed JSON in " + source + ": " + withoutExceptionId(e.what()));
  } catch (const json::out_of_range& e) {  // 406: number overflow
    throw InputError(fieldPath(), "must be finite (" + withoutExceptionId(e.what()) + ")");
  }
}

}  // namespace omniplan::json_fields

namespace omniplan::json_fields {

Vec3 vec3(const json& value, const std::string& path) {
  requireArray(value, path, 3);
  return {number(value[0], index(path, 0)), number(value[1], index(path, 1)),
          number(value[2], index(path, 2))};
}

json toJson(const Vec3& v) {
  return json::array({v(0), v(1), v(2)});
}

json toJson(const Mat3& m) {
  json rows = json::array();
  for (int i = 0; i < 3; ++i) rows.push_back(json::array({m(i, 0), m(i, 1), m(i, 2)}));
  return rows;
}

}  // namespace omniplan::json_fields
