#include "omniplan/core/trajectory_io.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "omniplan/dynamics/file_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

namespace omniplan {

using nlohmann::json;
namespace jf = json_fields;

namespace {

template <int N>
json rows(const std::vector<Eigen::Matrix<double, N, 1>>& values) {
  json out = json::array();
  for (const auto& v : values) {
    json row = json::array();
    for (int i = 0; i < N; ++i) row.push_back(v(i));
    out.push_back(row);
  }
  return out;
}

template <int N>
std::vector<Eigen::Matrix<double, N, 1>> parseRows(const json& j, const std::string& path,
                                                   std::size_t count) {
  jf::requireArray(j, path, 0);
  if (j.size() != count)
    throw InputError(path, "must have one row per time (" + std::to_string(count) + "), has " +
                               std::to_string(j.size()));
  std::vector<Eigen::Matrix<double, N, 1>> out(count);
  for (std::size_t k = 0; k < count; ++k) {
    const std::string row = jf::index(path, k);
    jf::requireArray(j[k], row, N);
    for (int i = 0; i < N; ++i) out[k](i) = jf::number(j[k][i], jf::index(row, i));
  }
  return out;
}

// The file's keys in their documented order.
const std::vector<std::string> kKeys = {
    "map",      "vehicle",         "stage",         "control_interpolation",
    "t",        "states",          "controls",      "reactions",
    "duration", "reaction_margin", "voltage_limit", "planner",
    "seed",     "planning_time",   "verification",  "waypoint_times"};

// Keys in documented order, one line per key, and one line per row of a table, so that the file
// is readable and diffs well (plain dump() sorts keys, and indented dumps put every number on
// its own line).
std::string formatFile(const json& j) {
  std::string out = "{\n";
  bool first = true;
  for (const std::string& key : kKeys) {
    if (!j.contains(key)) continue;  // optional (waypoint_times)
    const json& value = j.at(key);
    out += std::string(first ? "" : ",\n") + "  " + json(key).dump() + ": ";
    first = false;
    if (value.is_array() && !value.empty() && value[0].is_array()) {
      out += "[\n";
      for (std::size_t r = 0; r < value.size(); ++r)
        out += "    " + value[r].dump() + (r + 1 < value.size() ? ",\n" : "\n");
      out += "  ]";
    } else {
      out += value.dump();
    }
  }
  return out + "\n}\n";
}

}  // namespace

std::string controlInterpolationName(ControlInterpolation interpolation) {
  return interpolation == ControlInterpolation::ZeroOrderHold ? "zero_order_hold" : "linear";
}

ControlInterpolation controlInterpolationFromName(const std::string& name,
                                                  const std::string& path) {
  if (name == "zero_order_hold") return ControlInterpolation::ZeroOrderHold;
  if (name == "linear") return ControlInterpolation::Linear;
  throw InputError(path, "unknown control interpolation '" + name + "' (zero_order_hold, linear)");
}

json trajectoryToJson(const Trajectory& tr) {
  json j = {{"map", tr.map},
            {"vehicle", vehicleParamsToJson(tr.vehicle)},
            {"stage", tr.stage},
            {"control_interpolation", controlInterpolationName(tr.control_interpolation)},
            {"t", tr.t},
            {"states", rows(tr.states)},
            {"controls", rows(tr.controls)},
            {"reactions", rows(tr.reactions)},
            {"duration", tr.duration()},
            {"reaction_margin", tr.reaction_margin},
            {"voltage_limit", tr.voltage_limit},
            {"planner", tr.planner},
            {"seed", tr.seed},
            {"planning_time", tr.planning_time},
            {"verification", tr.verification}};
  if (!tr.waypoint_times.empty()) j["waypoint_times"] = tr.waypoint_times;
  return j;
}

Trajectory trajectoryFromJson(const json& j, const std::string& path) {
  jf::requireObject(j, path);
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find(kKeys.begin(), kKeys.end(), it.key()) == kKeys.end())
      throw InputError(jf::join(path, it.key()), "unknown key");
  auto field = [&](const char* key) { return jf::join(path, key); };
  auto member = [&](const char* key) -> const json& { return jf::member(j, path, key); };

  Trajectory tr;
  tr.map = jf::string(member("map"), field("map"));
  // Validated as a whole vehicle (a singular vehicle is refused here too).
  tr.vehicle = vehicleFromJson(member("vehicle"), field("vehicle")).params();
  tr.stage = jf::string(member("stage"), field("stage"));
  if (tr.stage.empty()) throw InputError(field("stage"), "must not be empty");
  tr.control_interpolation = controlInterpolationFromName(
      jf::string(member("control_interpolation"), field("control_interpolation")),
      field("control_interpolation"));

  const json& t = member("t");
  jf::requireArray(t, field("t"), 0);
  if (t.size() < 2)
    throw InputError(field("t"), "needs at least 2 times, has " + std::to_string(t.size()));
  for (std::size_t k = 0; k < t.size(); ++k) {
    tr.t.push_back(jf::number(t[k], jf::index(field("t"), k)));
    if (k > 0 && !(tr.t[k] > tr.t[k - 1]))
      throw InputError(jf::index(field("t"), k), "times must increase strictly");
  }
  const std::size_t n = tr.t.size();
  tr.states = parseRows<6>(member("states"), field("states"), n);
  tr.controls = parseRows<3>(member("controls"), field("controls"), n);
  tr.reactions = parseRows<3>(member("reactions"), field("reactions"), n);

  const double duration = jf::number(member("duration"), field("duration"));
  if (std::abs(duration - tr.duration()) > 1e-9 * (1 + std::abs(tr.duration())))
    throw InputError(field("duration"),
                     "must equal t[last] - t[0] = " + std::to_string(tr.duration()));
  tr.reaction_margin = jf::nonNegative(member("reaction_margin"), field("reaction_margin"));
  tr.voltage_limit = jf::positive(member("voltage_limit"), field("voltage_limit"));
  tr.planner = jf::string(member("planner"), field("planner"));
  const json& seed = member("seed");
  if (!seed.is_number_integer() ||
      (seed.is_number_integer() && !seed.is_number_unsigned() && seed.get<long long>() < 0))
    throw InputError(field("seed"), "must be a non-negative integer");
  tr.seed = seed.get<unsigned long>();
  tr.planning_time = jf::nonNegative(member("planning_time"), field("planning_time"));
  tr.verification = member("verification");
  jf::requireObject(tr.verification, field("verification"));
  if (jf::has(j, "waypoint_times")) {
    const json& times = j["waypoint_times"];
    jf::requireArray(times, field("waypoint_times"), 0);
    for (std::size_t k = 0; k < times.size(); ++k) {
      const std::string path = jf::index(field("waypoint_times"), k);
      const double t = jf::number(times[k], path);
      if (t < tr.t.front() || t > tr.t.back()) throw InputError(path, "outside [t[0], t[last]]");
      if (k > 0 && !(t > tr.waypoint_times.back()))
        throw InputError(path, "times must increase strictly");
      tr.waypoint_times.push_back(t);
    }
  }
  return tr;
}

void writeTrajectoryFile(const std::string& path, const Trajectory& trajectory) {
  const json& verification = trajectory.verification;
  if (!(verification.is_object() && verification.contains("passed") &&
        verification["passed"] == true))
    throw std::logic_error("writeTrajectoryFile: refusing to write '" + path +
                           "': the trajectory has not passed verification");
  writeFileAtomically(path, formatFile(trajectoryToJson(trajectory)), "trajectory");
}

Trajectory readTrajectoryFile(const std::string& path) {
  return trajectoryFromJson(jf::readFile(path, "trajectory"), "trajectory");
}

}  // namespace omniplan
