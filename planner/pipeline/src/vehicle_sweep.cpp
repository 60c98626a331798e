// sweepVehicles (docs/design.md §1): every vehicle of the grid, evaluated on worker threads and
// stored by index.
#include "omniplan/planner/vehicle_sweep.hpp"

#include <atomic>
#include <exception>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/constraints/static_condition.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"
#include "omniplan/profile/circle_profile.hpp"
#include "omniplan/profile/straight_acceleration.hpp"

namespace omniplan {

using nlohmann::json;
namespace ranges = input_ranges;

namespace {

// A range check of input_ranges, its error renamed to the library option `name`.
template <class Check>
void optionCheck(const std::string& name, Check check) {
  try {
    check(name);
  } catch (const InputError& e) {
    throw InputError::option(name, e.reason());
  }
}

// The vehicle JSON of grid cell `index`: the base with each parameter at its value there.
json cellVehicle(const SweepInput& input, const std::vector<std::vector<double>>& values,
                 std::size_t index, std::vector<double>& cell_values) {
  json vehicle = input.vehicle;
  cell_values.assign(values.size(), 0.0);
  for (std::size_t p = values.size(); p-- > 0;) {  // the last parameter varies fastest
    const std::vector<double>& axis = values[p];
    cell_values[p] = axis[index % axis.size()];
    index /= axis.size();
  }
  for (std::size_t p = 0; p < values.size(); ++p)
    setVehicleParameter(vehicle, input.parameters[p].name, cell_values[p]);
  return vehicle;
}

// The plan's duration on the input's map with `vehicle` (file form) as its vehicle: the map is
// written out with it and read back, so that every check of a map file applies to it.
double planDuration(const json& vehicle, const SweepInput& input, const PlanOptions& options,
                    std::string& why) {
  const Map& base = *input.map;
  json map_json = mapToJson(base);
  map_json["vehicle"] = vehicle;
  Map map = mapFromJson(map_json, std::filesystem::path(base.source).parent_path().string());
  map.source = base.source;
  const PlanResult r = planTrajectory(map, options);
  if (r.status != PlanStatus::kVerified) {
    why = r.message;
  } else if (r.trajectory.stage != "refined") {
    why = "no refined trajectory (the search's is kept: " + r.warning + ")";
  } else {
    return r.trajectory.duration();
  }
  return 0;
}

}  // namespace

std::string sweepStatusName(SweepStatus status) {
  switch (status) {
    case SweepStatus::kOk:
      return "ok";
    case SweepStatus::kInvalid:
      return "invalid";
    case SweepStatus::kNoSolution:
      break;
  }
  return "no solution";
}

std::vector<SweepMetric> sweepMetrics(bool with_plan) {
  std::vector<SweepMetric> metrics = {
      {"static_margin", "N", &SweepRow::static_margin},
      {"theorem2_radius", "V", &SweepRow::theorem2_radius},
      {"max_straight_acceleration", "m/s^2", &SweepRow::max_straight_acceleration},
      {"circle_top_speed", "m/s", &SweepRow::circle_top_speed},
      {"circle_lap_time", "s", &SweepRow::circle_lap_time},
  };
  if (with_plan) metrics.push_back({"plan_duration", "s", &SweepRow::plan_duration});
  return metrics;
}

void validate(const SweepInput& input) {
  const std::vector<SweepParameter>& parameters = input.parameters;
  if (parameters.empty() || parameters.size() > 2)
    throw InputError::option(
        "param", "give one or two parameters, not " + std::to_string(parameters.size()));
  const Vehicle base = vehicleFromJson(input.vehicle);  // a bad base vehicle is a bad file
  std::size_t rows = 1;
  std::set<std::string> names;
  for (const SweepParameter& p : parameters) {
    if (!names.insert(p.name).second)
      throw InputError::option("param", "'" + p.name + "' is given twice");
    if (!(p.count >= 1 && p.count <= kMaxSweepValues) || !std::isfinite(p.low) ||
        !std::isfinite(p.high) || (p.count == 1 ? p.high != p.low : !(p.low < p.high)))
      throw InputError::option("param", "'" + p.name + "': needs finite LO < HI and N in [2, " +
                                            std::to_string(kMaxSweepValues) +
                                            "], or LO = HI and N = 1");
    json probe = input.vehicle;
    setVehicleParameter(probe, p.name, p.low);  // names a number of the vehicle file
    rows *= static_cast<std::size_t>(p.count);
  }
  if (rows > static_cast<std::size_t>(kMaxSweepValues))
    throw InputError::option(
        "param", std::to_string(rows) + " vehicles, more than " + std::to_string(kMaxSweepValues));
  for (int k = 0; k < 3; ++k)
    if (!(std::abs(input.velocity(k)) <= ranges::kMaxSpeed))
      throw InputError::option("velocity", "must be 3 numbers in [-1000, 1000]");
  const ProfileLimits& l = input.limits;
  optionCheck("voltage",
              [&](const std::string& f) { ranges::voltageLimit(l.voltage_limit, f, false); });
  optionCheck("reaction_margin",
              [&](const std::string& f) { ranges::reactionMargin(l.reaction_margin, base, f); });
  if (l.friction)
    optionCheck("friction", [&](const std::string& f) { ranges::friction(*l.friction, f); });
  optionCheck("radius", [&](const std::string& f) {
    ranges::inRange(input.radius, 1e-3, ranges::kMaxCoordinate, f, "m");
  });
  if (!(input.directions >= 8 && input.directions <= 1'000'000))
    throw InputError::option("directions", "must be a whole number in [8, 1000000]");
  if (input.jobs < 0) throw InputError::option("jobs", "must be 0 (one per core) or more");
  if (input.map) validate(input.plan);
}

SweepRow evaluateSweptVehicle(const json& vehicle_json, const SweepInput& input,
                              const PlanOptions& plan) {
  SweepRow row;
  std::optional<Vehicle> built;
  try {
    built.emplace(vehicleFromJson(vehicle_json));
  } catch (const InputError& e) {
    row.status = SweepStatus::kInvalid;
    row.reason = e.what();
    return row;
  }
  const Vehicle& vehicle = *built;
  const ProfileLimits& limits = input.limits;
  std::vector<std::string> missing;
  // Each metric on its own: an exception (a run too long to finish, say) leaves only its own
  // column empty.
  auto measure = [&](const char* metric, std::optional<double>& out, auto compute) {
    std::string why;
    try {
      const double value = compute(why);
      if (why.empty() && std::isfinite(value)) out = value;
      if (why.empty() && !out) why = "not a finite number";
    } catch (const std::exception& e) {
      why = e.what();
    }
    if (!out) missing.push_back(std::string(metric) + ": " + why);
  };
  measure("static_margin", row.static_margin, [&](std::string&) {
    return StaticCondition(vehicle, limits.reaction_margin).minValue();
  });
  measure("theorem2_radius", row.theorem2_radius, [&](std::string&) {
    return theorem2Radius(vehicle, input.velocity, limits.reaction_margin);
  });
  measure("max_straight_acceleration", row.max_straight_acceleration, [&](std::string& why) {
    StraightAccelerationOptions options;
    options.directions = input.directions;
    const StraightAcceleration a = maxStraightAcceleration(vehicle, limits, options);
    why = a.message;
    return a.max_acceleration;
  });
  CircleSpec circle;  // tangent heading, counterclockwise
  circle.radius = input.radius;
  measure("circle_top_speed", row.circle_top_speed, [&](std::string& why) {
    const CircleAnalysis a = analyzeCircle(vehicle, circle, limits);
    why = a.message;
    return a.max_steady_rate * circle.radius;
  });
  measure("circle_lap_time", row.circle_lap_time, [&](std::string& why) {
    const double t = minimumLapTime(vehicle, circle, limits, 1.0);
    if (!std::isfinite(t)) why = "no rest-to-rest lap";
    return t;
  });
  if (input.map)
    measure("plan_duration", row.plan_duration,
            [&](std::string& why) { return planDuration(vehicle_json, input, plan, why); });
  if (!missing.empty()) {
    row.status = SweepStatus::kNoSolution;
    for (const std::string& m : missing) row.reason += (row.reason.empty() ? "" : "; ") + m;
  }
  return row;
}

SweepResult sweepVehicles(const SweepInput& input, const SweepProgress& progress) {
  validate(input);
  SweepResult result;
  result.parameters = input.parameters;
  result.with_plan = input.map.has_value();
  std::vector<std::vector<double>> values;
  std::size_t total = 1;
  for (const SweepParameter& p : input.parameters) {
    values.push_back(p.values());
    total *= values.back().size();
  }
  result.rows.resize(total);
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = static_cast<int>(std::min<std::size_t>(
      total, static_cast<std::size_t>(input.jobs > 0 ? input.jobs : hardware)));
  PlanOptions plan = input.plan;
  if (threads > 1) plan.jobs = 1;  // the vehicles are the parallel work
  plan.search_progress = {};       // a plan's own progress would interleave between threads
  plan.refinement_started = {};
  plan.refinement_progress = {};

  std::atomic<std::size_t> next{0};
  std::mutex report;  // progress calls, one at a time, and the first worker exception
  std::size_t done = 0;
  std::exception_ptr failure;
  auto work = [&] {
    for (std::size_t k; (k = next++) < total;) {
      try {
        std::vector<double> cell;
        const json vehicle = cellVehicle(input, values, k, cell);
        SweepRow row = evaluateSweptVehicle(vehicle, input, plan);
        row.parameters = std::move(cell);
        result.rows[k] = std::move(row);  // by index: the same rows for any number of threads
      } catch (...) {                     // a bug, not a row: rethrown on the caller's thread
        const std::lock_guard<std::mutex> lock(report);
        if (!failure) failure = std::current_exception();
        next = total;
      }
      const std::lock_guard<std::mutex> lock(report);
      ++done;
      if (progress && !failure) progress(done, total);
    }
  };
  if (threads <= 1) {
    work();
  } else {
    std::vector<std::thread> workers;
    for (int t = 0; t < threads; ++t) workers.emplace_back(work);
    for (std::thread& w : workers) w.join();
  }
  if (failure) std::rethrow_exception(failure);
  return result;
}

}  // namespace omniplan
