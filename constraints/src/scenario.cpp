#include "omniplan/constraints/scenario.hpp"
#include "omniplan/constraints/input_ranges.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/file_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

namespace omniplan {

using nlohmann::json;
namespace jf = json_fields;
namespace fs = std::filesystem;
namespace ranges = input_ranges;

namespace {

using jf::requireKnownKeys;

std::vector<double> increasingTimes(const json& value, const std::string& path) {
  jf::requireArray(value, path, 0);
  if (value.empty()) throw InputError(path, "must not be empty");
  std::vector<double> t;
  for (std::size_t k = 0; k < value.size(); ++k) {
    t.push_back(jf::number(value[k], jf::index(path, k)));
    if (k > 0 && !(t[k] > t[k - 1]))
      throw InputError(jf::index(path, k), "times must be strictly increasing");
  }
  return t;
}

// A 3-vector whose components are at most `limit` in size (voltages, velocities).
Vec3 boundedVec3(const json& value, const std::string& path, double limit, const char* unit) {
  const Vec3 x = jf::vec3(value, path);
  for (int k = 0; k < 3; ++k) ranges::inRange(x(k), -limit, limit, jf::index(path, k), unit);
  return x;
}

std::vector<Vec3> vectorRows(const json& value, const std::string& path, std::size_t rows,
                             double limit, const char* unit) {
  jf::requireArray(value, path, 0);
  if (value.size() != rows)
    throw InputError(path, "must have one row per time (" + std::to_string(rows) + "), has " +
                               std::to_string(value.size()));
  std::vector<Vec3> out;
  for (std::size_t k = 0; k < value.size(); ++k)
    out.push_back(boundedVec3(value[k], jf::index(path, k), limit, unit));
  return out;
}

// A number of the integrator's options in [lo, hi] (tolerances below 1e-14 cannot be met in
// double precision: the step would shrink until the step budget ends the run).
double optionalInRange(const json& object, const std::string& path, const char* key,
                       double fallback, double lo, double hi, const char* unit) {
  if (!jf::has(object, key)) return fallback;
  const std::string field = jf::join(path, key);
  return ranges::inRange(jf::number(object[key], field), lo, hi, field, unit);
}

ScenarioControl controlFromJson(const json& j, const std::string& path) {
  jf::requireObject(j, path);
  ScenarioControl c;
  const std::string type = jf::string(jf::member(j, path, "type"), jf::join(path, "type"));
  if (type == "constant") {
    requireKnownKeys(j, path, {"type", "U"});
    c.type = ScenarioControlType::kConstant;
    c.U = boundedVec3(jf::member(j, path, "U"), jf::join(path, "U"), ranges::kMaxVoltage, "V");
  } else if (type == "table") {
    requireKnownKeys(j, path, {"type", "interpolation", "t", "U"});
    c.type = ScenarioControlType::kTable;
    const std::string interpolation =
        jf::string(jf::member(j, path, "interpolation"), jf::join(path, "interpolation"));
    if (interpolation == "zero_order_hold")
      c.zero_order_hold = true;
    else if (interpolation != "linear")
      throw InputError(jf::join(path, "interpolation"),
                       "must be \"linear\" or \"zero_order_hold\", is \"" + interpolation + "\"");
    c.t = increasingTimes(jf::member(j, path, "t"), jf::join(path, "t"));
    c.rows = vectorRows(jf::member(j, path, "U"), jf::join(path, "U"), c.t.size(),
                        ranges::kMaxVoltage, "V");
  } else if (type == "circle_tracking") {
    requireKnownKeys(j, path, {"type", "radius", "angular_acceleration_rev", "turn", "gain"});
    c.type = ScenarioControlType::kCircleTracking;
    c.circle_radius = jf::positive(jf::member(j, path, "radius"), jf::join(path, "radius"));
    ranges::inRange(c.circle_radius, 0, ranges::kMaxCoordinate, jf::join(path, "radius"), "m");
    const std::string accel = jf::join(path, "angular_acceleration_rev");
    c.angular_acceleration_rev =
        ranges::inRange(jf::number(jf::member(j, path, "angular_acceleration_rev"), accel), -1e3,
                        1e3, accel, "rev/s^2");
    if (jf::has(j, "turn")) {
      const std::string turn = jf::string(j["turn"], jf::join(path, "turn"));
      if (turn == "right")
        c.clockwise = true;
      else if (turn != "left")
        throw InputError(jf::join(path, "turn"),
                         "must be \"left\" or \"right\", is \"" + turn + "\"");
    }
    c.gain = optionalInRange(j, path, "gain", 0.0, 0, 1e6, "1/s");
  } else if (type == "velocity_tracking") {
    requireKnownKeys(j, path, {"type", "t", "v", "gain"});
    c.type = ScenarioControlType::kVelocityTracking;
    c.t = increasingTimes(jf::member(j, path, "t"), jf::join(path, "t"));
    c.rows = vectorRows(jf::member(j, path, "v"), jf::join(path, "v"), c.t.size(),
                        ranges::kMaxSpeed, "m/s");
    c.gain = optionalInRange(j, path, "gain", 0.0, 0, 1e6, "1/s");
  } else {
    throw InputError(jf::join(path, "type"),
                     "must be one of \"constant\", \"table\", \"circle_tracking\", "
                     "\"velocity_tracking\", is \"" +
                         type + "\"");
  }
  return c;
}

std::shared_ptr<const Vehicle> vehicleFromScenario(const json& value, const std::string& path,
                                                   const std::string& base_dir) {
  if (value.is_string()) {
    fs::path file = value.get<std::string>();
    if (file.is_relative()) file = fs::path(base_dir) / file;
    return std::make_shared<const Vehicle>(
        vehicleFromJson(jf::readFile(file.string(), path), path));
  }
  if (!value.is_object())
    throw InputError(path, "must be a vehicle file path (string) or an inline vehicle object");
  return std::make_shared<const Vehicle>(vehicleFromJson(value, path));
}

SimState initialFromJson(const json& j, const std::string& path) {
  jf::requireObject(j, path);
  requireKnownKeys(j, path, {"x", "y", "theta", "v", "chi"});
  SimState s = SimState::Zero();
  const double far = ranges::kMaxCoordinate;
  s(0) = optionalInRange(j, path, "x", 0.0, -far, far, "m");
  s(1) = optionalInRange(j, path, "y", 0.0, -far, far, "m");
  s(2) = optionalInRange(j, path, "theta", 0.0, -ranges::kMaxAngle, ranges::kMaxAngle, "rad");
  if (jf::has(j, "v"))
    s.segment<3>(3) = boundedVec3(j["v"], jf::join(path, "v"), ranges::kMaxSpeed, "m/s");
  if (jf::has(j, "chi"))
    s.segment<3>(6) = boundedVec3(j["chi"], jf::join(path, "chi"), ranges::kMaxAngle, "rad");
  return s;
}

void paperFromJson(const json& j, const std::string& path, Scenario& s) {
  jf::requireObject(j, path);
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = it.key(), field = jf::join(path, key);
    if (key == "note") {
      s.paper_note = jf::string(*it, field);
    } else if (key == "first_zero_wheel") {
      const double w = jf::number(*it, field);
      if (w != 1 && w != 2 && w != 3) throw InputError(field, "must be 1, 2 or 3");
      s.paper_first_zero_wheel = static_cast<int>(w);
    } else {
      const auto& names = noOverturnEventNames();
      if (key != "first_zero" && std::find(names.begin(), names.end(), key) == names.end())
        throw InputError(field,
                         "unknown field (expected an event name, first_zero, "
                         "first_zero_wheel or note)");
      if (!it->is_null()) s.paper_times[key] = jf::nonNegative(*it, field);
    }
  }
}

// ---- Reference motions ----

// Circle of radius R_traj, heading on the tangent (docs/model.md §8): v1 = 0, v2 = 2π R_traj ε t,
// v3 = ±2π Λ ε t.
struct CircleReference {
  Vec3 acceleration;  // v̇_ref, constant
  Vec3 operator()(double t) const { return acceleration * t; }
};

CircleReference circleReference(const Scenario& s) {
  const double two_pi_eps = 2 * kPi * s.control.angular_acceleration_rev;
  const double turn = s.control.clockwise ? -1.0 : 1.0;
  return {Vec3(0, two_pi_eps * s.control.circle_radius, turn * two_pi_eps * s.vehicle->lambda())};
}

// Piecewise-linear v_ref through the rows, held outside; v̇_ref is the slope of the piece.
struct PiecewiseLinearReference {
  std::vector<double> t;
  std::vector<Vec3> v;
  std::size_t piece(double time) const {
    return static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin()) - 1;
  }
  Vec3 value(double time) const {
    if (time <= t.front()) return v.front();
    if (time >= t.back()) return v.back();
    const std::size_t k = piece(time);
    const double s = (time - t[k]) / (t[k + 1] - t[k]);
    return (1 - s) * v[k] + s * v[k + 1];
  }
  Vec3 slope(double time) const {
    if (time < t.front() || time >= t.back()) return Vec3::Zero();
    const std::size_t k = piece(time);
    return (v[k + 1] - v[k]) / (t[k + 1] - t[k]);
  }
};

}  // namespace

Scenario scenarioFromJson(const json& j, const std::string& base_dir, const std::string& path) {
  jf::requireObject(j, path);
  requireKnownKeys(j, path,
                   {"name", "description", "vehicle", "duration", "margin", "initial", "control",
                    "sample_interval", "integrator", "paper"});
  Scenario s;
  s.name = jf::string(jf::member(j, path, "name"), jf::join(path, "name"));
  if (s.name.empty()) throw InputError(jf::join(path, "name"), "must not be empty");
  if (jf::has(j, "description"))
    s.description = jf::string(j["description"], jf::join(path, "description"));
  s.vehicle =
      vehicleFromScenario(jf::member(j, path, "vehicle"), jf::join(path, "vehicle"), base_dir);
  s.duration =
      checkedScenarioDuration(jf::memberNumber(j, path, "duration"), jf::join(path, "duration"));
  if (jf::has(j, "margin"))
    s.margin = ranges::reactionMargin(jf::number(j["margin"], jf::join(path, "margin")), *s.vehicle,
                                      jf::join(path, "margin"));
  s.sample_interval =
      optionalInRange(j, path, "sample_interval", 0.01, 1e-6, kMaxScenarioDuration, "s");
  if (jf::has(j, "initial")) s.initial = initialFromJson(j["initial"], jf::join(path, "initial"));
  s.control = controlFromJson(jf::member(j, path, "control"), jf::join(path, "control"));
  if (jf::has(j, "integrator")) {
    const std::string ip = jf::join(path, "integrator");
    const json& integrator = j["integrator"];
    jf::requireObject(integrator, ip);
    requireKnownKeys(integrator, ip, {"abs_tol", "rel_tol", "max_step", "event_tolerance"});
    s.abs_tol = optionalInRange(integrator, ip, "abs_tol", s.abs_tol, 1e-14, 1, "");
    s.rel_tol = optionalInRange(integrator, ip, "rel_tol", s.rel_tol, 1e-14, 1, "");
    s.max_step =
        optionalInRange(integrator, ip, "max_step", s.max_step, 1e-6, kMaxScenarioDuration, "s");
    s.event_tolerance =
        optionalInRange(integrator, ip, "event_tolerance", s.event_tolerance, 1e-12, 1, "s");
  }
  if (jf::has(j, "paper")) paperFromJson(j["paper"], jf::join(path, "paper"), s);
  return s;
}

double checkedScenarioDuration(double duration, const std::string& field) {
  if (!(duration > 0 && duration <= kMaxScenarioDuration))
    throw InputError(field, "must be in (0, 10000] s");
  return duration;
}

Scenario loadScenario(const std::string& filename) {
  const json j = jf::readFile(filename, "scenario");
  return scenarioFromJson(j, fs::path(filename).parent_path().string(), "scenario");
}

ControlLaw scenarioControlLaw(const Scenario& s) {
  const ScenarioControl& c = s.control;
  switch (c.type) {
    case ScenarioControlType::kConstant:
      return constantControl(c.U);
    case ScenarioControlType::kTable:
      return tableControl(c.t, c.rows, c.zero_order_hold);
    case ScenarioControlType::kCircleTracking: {
      const CircleReference ref = circleReference(s);
      return trackingControl(
          *s.vehicle, ref, [a = ref.acceleration](double) { return a; }, c.gain);
    }
    case ScenarioControlType::kVelocityTracking: {
      const auto ref =
          std::make_shared<const PiecewiseLinearReference>(PiecewiseLinearReference{c.t, c.rows});
      return trackingControl(
          *s.vehicle, [ref](double t) { return ref->value(t); },
          [ref](double t) { return ref->slope(t); }, c.gain);
    }
  }
  throw std::logic_error("unknown control type");
}

std::vector<double> scenarioBreakpoints(const Scenario& s) {
  // Table rows: jumps (zero-order hold) or kinks (linear); velocity profile: v̇_ref jumps.
  if (s.control.type == ScenarioControlType::kTable ||
      s.control.type == ScenarioControlType::kVelocityTracking)
    return s.control.t;
  return {};
}

const std::array<std::string, kNoOverturnEventCount>& noOverturnEventNames() {
  static const std::array<std::string, kNoOverturnEventCount> names = {
      "N1_zero",   "N2_zero", "N3_zero", "N1_margin", "N2_margin",
      "N3_margin", "ball2",   "ball3",   "ball4"};
  return names;
}

// ---- Monitor ----

NoOverturnMonitor::NoOverturnMonitor(std::shared_ptr<const Vehicle> vehicle, double margin)
    : vehicle_(std::move(vehicle)),
      margin_(margin),
      bound_(std::make_shared<const Theorem4Bound>(*vehicle_)) {}

Vec3 NoOverturnMonitor::reactions(const Vec3& v, const Vec3& U) const {
  return omniplan::reactions(*vehicle_, v, U);
}

double NoOverturnMonitor::theorem2(const Vec3& v) const {
  return theorem2Radius(*vehicle_, v, margin_);
}

double NoOverturnMonitor::theorem3(const Vec3& v) const {
  return theorem3Radius(*vehicle_, std::hypot(v(0), v(1)), v(2) / vehicle_->lambda(), margin_);
}

double NoOverturnMonitor::theorem4(const Vec3& v) const {
  return theorem4AtEnergy(kineticEnergy(*vehicle_, v));
}

double NoOverturnMonitor::theorem4AtEnergy(double energy) const {
  return bound_->radius(energy, margin_);
}

std::vector<EventFunction> noOverturnEvents(const NoOverturnMonitor& monitor) {
  const auto& names = noOverturnEventNames();
  // Each event holds its own copy of the monitor (which shares the vehicle and the bound).
  std::vector<EventFunction> events;
  for (int i = 0; i < 3; ++i)
    events.push_back({names[i], [monitor, i](double, const SimState& s, const Vec3& U) {
                        return monitor.reactions(s.segment<3>(3), U)(i);
                      }});
  for (int i = 0; i < 3; ++i)
    events.push_back({names[3 + i], [monitor, i](double, const SimState& s, const Vec3& U) {
                        return monitor.reactions(s.segment<3>(3), U)(i) - monitor.margin();
                      }});
  events.push_back({names[6], [monitor](double, const SimState& s, const Vec3& U) {
                      return monitor.theorem2(s.segment<3>(3)) - U.norm();
                    }});
  events.push_back({names[7], [monitor](double, const SimState& s, const Vec3& U) {
                      return monitor.theorem3(s.segment<3>(3)) - U.norm();
                    }});
  events.push_back({names[8], [monitor](double, const SimState& s, const Vec3& U) {
                      return monitor.theorem4(s.segment<3>(3)) - U.norm();
                    }});
  return events;
}

SimulationOptions scenarioSimulationOptions(const Scenario& scenario) {
  SimulationOptions options;
  options.t_end = scenario.duration;
  options.abs_tol = scenario.abs_tol;
  options.rel_tol = scenario.rel_tol;
  options.max_step = scenario.max_step;
  options.sample_interval = scenario.sample_interval;
  options.event_tolerance = scenario.event_tolerance;
  options.breakpoints = scenarioBreakpoints(scenario);
  options.max_steps = kMaxScenarioSteps;
  options.max_samples = kMaxScenarioSamples;
  return options;
}

ScenarioResult runScenario(const Scenario& scenario,
                           const std::vector<EventFunction>& extra_events) {
  const NoOverturnMonitor monitor(scenario.vehicle, scenario.margin);
  std::vector<EventFunction> events = noOverturnEvents(monitor);
  events.insert(events.end(), extra_events.begin(), extra_events.end());
  const SimulationOptions options = scenarioSimulationOptions(scenario);
  ScenarioResult result;
  try {
    result.simulation = simulate(*scenario.vehicle, scenario.initial, 0.0,
                                 scenarioControlLaw(scenario), events, options);
  } catch (const SimulationError& e) {
    // Named by the input that decides it: the sampling, the step bound, or the voltages.
    switch (e.kind()) {
      case SimulationError::Kind::kTooManySamples:
        throw InputError("scenario.sample_interval", e.what());
      case SimulationError::Kind::kTooManySteps:
        throw InputError("scenario.integrator",
                         std::string(e.what()) + " (too large voltages or too tight tolerances)");
      case SimulationError::Kind::kNonFinite:
        throw InputError("scenario.control",
                         std::string(e.what()) + " (the voltages are too large)");
    }
    throw;
  }
  for (std::size_t e = 0; e < kNoOverturnEventCount; ++e)
    result.events[e] = result.simulation.first_event_time[e];
  for (int i = 0; i < 3; ++i) {
    const auto& t = result.events[i];
    if (t && (!result.first_zero_time || *t < *result.first_zero_time)) {
      result.first_zero_time = t;
      result.first_zero_wheel = i + 1;
    }
  }
  return result;
}

void writeSamplesCsv(const Scenario& scenario, const ScenarioResult& result,
                     const std::string& filename) {
  const NoOverturnMonitor monitor(scenario.vehicle, scenario.margin);
  const SimulationResult& sim = result.simulation;
  std::string out = "t,x,y,theta,v1,v2,v3,chi1,chi2,chi3,U1,U2,U3,N1,N2,N3,r2,r3,r4\n";
  auto add = [&](double x, bool last) {
    out += fmt::format("{:.12g}", x);
    out += last ? '\n' : ',';
  };
  for (std::size_t k = 0; k < sim.t.size(); ++k) {
    const SimState& s = sim.states[k];
    const Vec3 v = s.segment<3>(3), U = sim.controls[k];
    const Vec3 N = monitor.reactions(v, U);
    add(sim.t[k], false);
    for (int c = 0; c < 9; ++c) add(s(c), false);
    for (int c = 0; c < 3; ++c) add(U(c), false);
    for (int c = 0; c < 3; ++c) add(N(c), false);
    add(monitor.theorem2(v), false);
    add(monitor.theorem3(v), false);
    add(monitor.theorem4(v), true);
  }
  writeFileAtomically(filename, out, "samples");
}

}  // namespace omniplan
