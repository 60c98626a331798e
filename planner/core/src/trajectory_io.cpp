#include "omniplan/core/trajectory_io.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/dynamics/file_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

namespace omniplan {

const char* const kFeedbackStateError =
    "e = (x_ref - x, y_ref - y, wrap(theta_ref - theta), v1_ref - v1, v2_ref - v2, v3_ref - v3): "
    "the reference state minus the state of the body point where this file's vehicle has its "
    "centre of mass, positions in the world frame, pseudovelocities as in states, the heading "
    "difference wrapped to (-pi, pi]; U = clamp(controls(t) + K(t) e, -voltage_limit, "
    "voltage_limit) with K row-major 3x6; the reference, the controls and K linear in t between "
    "knots, theta unwrapped along the file";

using nlohmann::json;
namespace jf = json_fields;
namespace ranges = input_ranges;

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

// The file's keys in their documented order; the optional ones (absent in older files) last.
const json_fields::KeyList kKeys = {
    "map",      "vehicle",         "stage",         "control_interpolation",
    "t",        "states",          "controls",      "reactions",
    "duration", "reaction_margin", "voltage_limit", "planner",
    "seed",     "planning_time",   "verification",  "waypoint_times",
    "feedback", "uncertainty"};

json feedbackToJson(const TrajectoryFeedback& f) {
  json gains = json::array();
  for (const FeedbackGain& K : f.gains) {
    json row = json::array();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 6; ++j) row.push_back(K(i, j));  // row-major
    gains.push_back(row);
  }
  const TrackingWeights& w = f.weights;
  return {{"state_error", kFeedbackStateError},
          {"gains", gains},
          {"voltage_reserve", f.voltage_reserve},
          {"weights",
           {{"position", w.position},
            {"heading", w.heading},
            {"speed", w.speed},
            {"yaw_speed", w.yaw_speed},
            {"voltage", w.voltage},
            {"final_factor", w.final_factor}}}};
}

TrajectoryFeedback feedbackFromJson(const json& j, const std::string& path, std::size_t knots) {
  jf::requireObject(j, path);
  jf::requireKnownKeys(j, path, {"state_error", "gains", "voltage_reserve", "weights"});
  TrajectoryFeedback f;
  const std::string error_field = jf::join(path, "state_error");
  if (jf::string(jf::member(j, path, "state_error"), error_field) != kFeedbackStateError)
    throw InputError(error_field,
                     "is not the error these gains are defined for (docs/formats.md §6.1)");
  const std::string gains_field = jf::join(path, "gains");
  for (const auto& row : parseRows<18>(jf::member(j, path, "gains"), gains_field, knots))
    f.gains.push_back(Eigen::Map<const Eigen::Matrix<double, 3, 6, Eigen::RowMajor>>(row.data()));
  f.voltage_reserve =
      jf::nonNegative(jf::member(j, path, "voltage_reserve"), jf::join(path, "voltage_reserve"));
  if (jf::has(j, "weights"))
    f.weights = trackingWeightsFromJson(jf::member(j, path, "weights"), jf::join(path, "weights"));
  return f;
}

}  // namespace

TrackingWeights trackingWeightsFromJson(const json& w, const std::string& path) {
  jf::requireObject(w, path);
  jf::requireKnownKeys(w, path,
                       {"position", "heading", "speed", "yaw_speed", "voltage", "final_factor"});
  TrackingWeights out;
  for (auto [key, value] : {std::pair{"position", &out.position},
                            {"heading", &out.heading},
                            {"speed", &out.speed},
                            {"yaw_speed", &out.yaw_speed},
                            {"voltage", &out.voltage},
                            {"final_factor", &out.final_factor}})
    if (jf::has(w, key)) *value = jf::positive(jf::member(w, path, key), jf::join(path, key));
  return out;
}

namespace {

// A value on one line, except a table (an array of arrays): one row a line at `indent`.
std::string valueText(const json& value, const std::string& indent) {
  if (!(value.is_array() && !value.empty() && value[0].is_array())) return value.dump();
  std::string out = "[\n";
  for (std::size_t r = 0; r < value.size(); ++r)
    out += indent + "  " + value[r].dump() + (r + 1 < value.size() ? ",\n" : "\n");
  return out + indent + "]";
}

// Keys in documented order, one line per key, and one line per row of a table, so that the file
// is readable and diffs well (plain dump() sorts keys, and indented dumps put every number on
// its own line). The feedback object has one line per member, in documented order.
std::string formatFile(const json& j) {
  std::vector<std::string> keys;
  for (const std::string& key : kKeys)
    if (j.contains(key)) keys.push_back(key);
  std::string out = "{\n";
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const json& value = j.at(keys[k]);
    out += "  " + json(keys[k]).dump() + ": ";
    if (keys[k] == "feedback") {
      const char* separator = "{\n";
      for (const char* member : {"state_error", "gains", "voltage_reserve", "weights"}) {
        out += separator + std::string("    ") + json(member).dump() + ": " +
               valueText(value.at(member), "    ");
        separator = ",\n";
      }
      out += "\n  }";
    } else {
      out += valueText(value, "  ");
    }
    out += k + 1 < keys.size() ? ",\n" : "\n";
  }
  return out + "}\n";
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
  if (tr.feedback) j["feedback"] = feedbackToJson(*tr.feedback);
  if (tr.uncertainty) j["uncertainty"] = toJson(*tr.uncertainty);
  return j;
}

Trajectory trajectoryFromJson(const json& j, const std::string& path) {
  jf::requireObject(j, path);
  jf::requireKnownKeys(j, path, kKeys);
  auto field = [&](const char* key) { return jf::join(path, key); };
  auto member = [&](const char* key) -> const json& { return jf::member(j, path, key); };

  Trajectory tr;
  tr.map = jf::string(member("map"), field("map"));
  // Validated as a whole vehicle (a singular vehicle is refused here too).
  const Vehicle vehicle = vehicleFromJson(member("vehicle"), field("vehicle"));
  tr.vehicle = vehicle.params();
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
  // Poses and velocities within the accepted ranges (docs/formats.md §9).
  for (std::size_t k = 0; k < n; ++k) {
    const std::string row = jf::index(field("states"), k);
    const double limits[6] = {ranges::kMaxCoordinate, ranges::kMaxCoordinate, ranges::kMaxAngle,
                              ranges::kMaxSpeed,      ranges::kMaxSpeed,      ranges::kMaxSpeed};
    const char* units[6] = {"m", "m", "rad", "m/s", "m/s", "m/s"};
    for (int c = 0; c < 6; ++c)
      ranges::inRange(tr.states[k](c), -limits[c], limits[c], jf::index(row, c), units[c]);
  }
  tr.controls = parseRows<3>(member("controls"), field("controls"), n);
  tr.reactions = parseRows<3>(member("reactions"), field("reactions"), n);

  const double duration = jf::number(member("duration"), field("duration"));
  if (std::abs(duration - tr.duration()) > 1e-9 * (1 + std::abs(tr.duration())))
    throw InputError(field("duration"),
                     "must equal t[last] - t[0] = " + std::to_string(tr.duration()));
  tr.reaction_margin =
      ranges::reactionMargin(jf::number(member("reaction_margin"), field("reaction_margin")),
                             vehicle, field("reaction_margin"));
  tr.voltage_limit = ranges::voltageLimit(
      jf::number(member("voltage_limit"), field("voltage_limit")), field("voltage_limit"), false);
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
  if (jf::has(j, "feedback")) tr.feedback = feedbackFromJson(j["feedback"], field("feedback"), n);
  if (jf::has(j, "uncertainty"))
    tr.uncertainty = parseUncertainty(j["uncertainty"], field("uncertainty"));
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
