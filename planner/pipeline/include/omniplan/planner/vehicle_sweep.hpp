#pragma once
// The job of `omniplan sweep` (docs/design.md §1): one or two vehicle parameters varied over an
// even grid, and for each vehicle its static margin, Theorem 2's radius, the largest straight
// acceleration, the top speed and lap time on a circle and, with a map, the plan's duration.
// Every vehicle is a row; an invalid one or one without an answer is a row with its reason,
// never an exception. Plain input and output structs.
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "omniplan/core/map.hpp"
#include "omniplan/planner/plan.hpp"
#include "omniplan/profile/path_profile.hpp"

namespace omniplan {

// ---- Parameters: a key of the vehicle file and its values ----

// `count` values evenly spaced from `low` to `high` (both included); count = 1: `low` alone,
// and then `high` equals `low`.
struct SweepParameter {
  std::string name;  // the vehicle file's key (vehicleParameterNames)
  double low = 0, high = 0;
  int count = 1;
  // low + (high − low) k / (count − 1) to 15 significant digits; the first is low, the last high.
  std::vector<double> values() const;
};

inline constexpr int kMaxSweepValues = 100'000;  // per parameter, and rows in all

// "NAME=LO:HI:N" → the parameter: LO, HI finite, N a whole number in [1, kMaxSweepValues], LO < HI
// when N ≥ 2 and LO = HI when N = 1 ("NAME=LO:LO:1"). InputError::option("param", ...) otherwise.
// The name is not checked here (see setVehicleParameter).
SweepParameter parseSweepParameter(const std::string& text);

// The parameters a vehicle file (the JSON of vehicleParamsToJson) can be swept in: every
// top-level number; wheels.<key> (all three wheels) and wheels[i].<key> for
// each number of a wheel; motor.<key> for each number of the motor block when there is one.
std::vector<std::string> vehicleParameterNames(const nlohmann::json& vehicle);
// The unit of a parameter for labels ("kg", "m", "rad", ...; "" when it has none or is unknown).
std::string vehicleParameterUnit(const std::string& name);
// Sets parameter `name` of the vehicle JSON to `value` (every wheel's for wheels.<key>).
// InputError::option("param", ...) naming the key, with the known names, when the vehicle has no
// such parameter; a motor.<key> on a vehicle without a motor block says so.
void setVehicleParameter(nlohmann::json& vehicle, const std::string& name, double value);

// ---- The sweep ----

struct SweepInput {
  nlohmann::json vehicle;                  // the base vehicle, file form (vehicleParamsToJson)
  std::vector<SweepParameter> parameters;  // one or two, distinct names
  Vec3 velocity = Vec3::Zero();            // v of theorem2_radius: v1, v2 [m/s], v3 = Λθ̇
  // U_max (finite), ε and μ of static_margin, theorem2_radius (ε), the straight acceleration and
  // the circle; motion caps are not used.
  ProfileLimits limits = [] {
    ProfileLimits l;
    l.voltage_limit = 24;  // V, `sweep`'s default without a map
    return l;
  }();
  double radius = 1;     // of the circle [m], tangent heading, counterclockwise
  int directions = 360;  // ψ sampled for the straight acceleration (maxStraightAcceleration)
  // plan_duration on this map with the swept vehicle, under the map's own limits; the map's
  // vehicle is replaced and the map checked again, as a map file naming that vehicle would be.
  std::optional<Map> map;
  PlanOptions plan;  // of each plan; its jobs is set to 1 when jobs > 1 (no oversubscription)
  int jobs = 0;      // vehicles evaluated at once; 0: one per hardware thread
};

enum class SweepStatus {
  kOk,          // every metric has a value
  kInvalid,     // the vehicle file's loader refuses the swept vehicle (`reason`)
  kNoSolution,  // a valid vehicle for which some metric has no value (`reason`)
};
std::string sweepStatusName(SweepStatus status);  // "ok", "invalid", "no solution"

struct SweepRow {
  std::vector<double> parameters;         // the values, in SweepInput::parameters' order
  std::optional<double> static_margin;    // min_i N_i − ε at rest [N] (StaticCondition)
  std::optional<double> theorem2_radius;  // r2(v) [V]
  std::optional<double> max_straight_acceleration;  // a* [m/s²] (maxStraightAcceleration)
  std::optional<double> circle_top_speed;           // ω* R [m/s]
  std::optional<double> circle_lap_time;            // one lap from rest to rest [s]
  std::optional<double> plan_duration;              // the refined plan's T [s] (with a map)
  SweepStatus status = SweepStatus::kOk;
  std::string reason;  // "" when ok; else "<metric>: <why>" for each missing one, "; " between
};

// A metric: its column's name, its unit and the row's value.
struct SweepMetric {
  const char* name;  // the column ("static_margin", ...)
  const char* unit;  // "N", "V", "m/s^2", "m/s", "s"
  std::optional<double> SweepRow::*value;
};

// The columns after the parameters: every metric, plan_duration only `with_plan`.
std::vector<SweepMetric> sweepMetrics(bool with_plan);

struct SweepResult {
  std::vector<SweepParameter> parameters;
  bool with_plan = false;
  // The grid, the first parameter's value outermost: row k = i1 · count2 + i2.
  std::vector<SweepRow> rows;
};

// Checks the input (InputError::option naming the field: "param", "velocity", "voltage",
// "reaction_margin", "friction", "radius", "directions", "jobs", or the plan's options).
void validate(const SweepInput& input);

// Called after each vehicle, one call at a time, from the worker threads: vehicles done, total.
using SweepProgress = std::function<void(std::size_t done, std::size_t total)>;

// Every vehicle of the grid; the rows are stored by index, so the result does not depend on
// `jobs` (with a map, as long as no plan stops at a time limit).
SweepResult sweepVehicles(const SweepInput& input, const SweepProgress& progress = {});

// One vehicle (the JSON after the parameters are set) with the input's options: a row without
// its parameter values. `plan` is the plan's options as sweepVehicles passes them.
SweepRow evaluateSweptVehicle(const nlohmann::json& vehicle, const SweepInput& input,
                              const PlanOptions& plan);

// ---- Outputs (docs/formats.md §7.6) ----

// CSV: a header of the parameters' names then the metrics, status, reason; one line a row,
// numbers in shortest round-trip form, missing ones empty.
std::string sweepCsv(const SweepResult& result);
// {"parameters": [...], "options": {...}, "rows": [{<name>: value or null, ..., "status",
// "reason"}]}; no timing and not `jobs`, so that it is the same for any --jobs.
nlohmann::json sweepJson(const SweepResult& result, const SweepInput& input);
// The aligned text table of the CLI.
std::string sweepTable(const SweepResult& result);
// The SVG: one parameter, a line plot per metric; two, a heat map per metric.
std::string sweepPlot(const SweepResult& result, const std::string& title);

struct SweepOutputs {
  std::string csv_file;   // --out
  std::string plot_file;  // --plot
};
// Before the work: InputError::option("csv_file" / "plot_file", "cannot write ...").
void checkSweepOutputs(const SweepOutputs& outputs);
// Writes each file atomically.
void writeSweepOutputs(const SweepResult& result, const SweepOutputs& outputs,
                       const std::string& title);

}  // namespace omniplan
