#pragma once
// Simulation scenarios (docs/formats.md §4): a vehicle, an initial state, a control law and
// the times the paper reports. The runner simulates a scenario with the no-overturn events
// (N_i reaches 0 or the margin ε, ‖U‖ leaves the balls of Theorems 2–4) and writes samples.
#include <array>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/dynamics/simulate.hpp"

namespace omniplan {

enum class ScenarioControlType {
  kConstant,          // U fixed
  kTable,             // U(t) from a table, linear or zero-order hold
  kCircleTracking,    // the paper's Example II: circle with the heading on the tangent
  kVelocityTracking,  // piecewise-linear pseudovelocity profile v_ref(t)
};

struct ScenarioControl {
  ScenarioControlType type = ScenarioControlType::kConstant;
  Vec3 U = Vec3::Zero();                  // constant
  std::vector<double> t;                  // table and velocity_tracking: strictly increasing times
  std::vector<Vec3> rows;                 // table: U rows [V]; velocity_tracking: v rows
  bool zero_order_hold = false;           // table
  double circle_radius = 1.0;             // R_traj [m]
  double angular_acceleration_rev = 0.0;  // ε_traj [rev/s²]
  bool clockwise = false;                 // circle_tracking: turn right (v3 < 0) instead of left
  double gain = 0.0;  // tracking: feedback gain [1/s]; 0 is pure inverse dynamics
};

struct Scenario {
  std::string name;
  std::string description;
  std::shared_ptr<const Vehicle> vehicle;  // shared: event functions and bounds keep it alive
  double duration = 0;                     // s, from t = 0
  double margin = 0;                       // ε [N]
  double sample_interval = 0.01;           // s
  SimState initial = SimState::Zero();
  ScenarioControl control;
  double abs_tol = 1e-10, rel_tol = 1e-10, max_step = 0.01, event_tolerance = 1e-7;
  // The paper's reported times [s] by event name (or "first_zero": any reaction reaches 0);
  // a null entry in the file (nothing reported) is absent here.
  std::map<std::string, double> paper_times;
  std::optional<int> paper_first_zero_wheel;  // 1-based, as the paper names it
  std::string paper_note;
};

// Parses and validates (errors name the field under `path`, e.g.
// "scenario.control.U[1]: must be a number"). A vehicle given as a string is a file path
// relative to `base_dir`.
Scenario scenarioFromJson(const nlohmann::json& j, const std::string& base_dir,
                          const std::string& path = "scenario");
Scenario loadScenario(const std::string& filename);

// The work one simulation may take (docs/formats.md §4.2): at most kMaxScenarioDuration seconds,
// kMaxScenarioSteps accepted integrator steps and kMaxScenarioSamples samples. A run beyond them
// is refused (a tolerance the controller cannot meet would otherwise never end).
inline constexpr double kMaxScenarioDuration = 1e4;  // s
inline constexpr std::size_t kMaxScenarioSteps = 2'000'000;
inline constexpr std::size_t kMaxScenarioSamples = 2'000'000;
// A duration in (0, kMaxScenarioDuration], else InputError(field, …).
double checkedScenarioDuration(double duration, const std::string& field);

// The control law of a scenario and the times where it is not smooth (restart points).
ControlLaw scenarioControlLaw(const Scenario& scenario);
std::vector<double> scenarioBreakpoints(const Scenario& scenario);
// The integrator settings of a scenario's run: its duration, tolerances, sample grid, breakpoints.
SimulationOptions scenarioSimulationOptions(const Scenario& scenario);

// The nine event names, in the order of ScenarioResult::events.
constexpr std::size_t kNoOverturnEventCount = 9;
const std::array<std::string, kNoOverturnEventCount>& noOverturnEventNames();

// What the events and the samples report at one state: N, and the radii r2, r3, r4 of
// Theorems 2–4 (r3 from v_S = |(v1, v2)| and ω = v3/Λ, r4 from H = ½ vᵀK v).
class NoOverturnMonitor {
 public:
  NoOverturnMonitor(std::shared_ptr<const Vehicle> vehicle, double margin);
  const Vehicle& vehicle() const { return *vehicle_; }
  double margin() const { return margin_; }
  Vec3 reactions(const Vec3& v, const Vec3& U) const;
  double theorem2(const Vec3& v) const;
  double theorem3(const Vec3& v) const;
  double theorem4(const Vec3& v) const;
  // r4 at an energy H given directly (e.g. 2T for the comparison with the paper's figures).
  double theorem4AtEnergy(double energy) const;

 private:
  std::shared_ptr<const Vehicle> vehicle_;
  double margin_;
  std::shared_ptr<const Theorem4Bound> bound_;  // holds a pointer to *vehicle_
};

// N1..3_zero (N_i ≤ 0), N1..3_margin (N_i ≤ ε), ball2..4 (‖U‖ ≥ r_k), in that order.
std::vector<EventFunction> noOverturnEvents(const NoOverturnMonitor& monitor);

struct ScenarioResult {
  SimulationResult simulation;  // first_event_time: the nine events, then any extra ones
  std::array<std::optional<double>, kNoOverturnEventCount> events;
  std::optional<double> first_zero_time;  // the first N_i to reach 0
  int first_zero_wheel = 0;               // 1-based; 0 if none
};

// Simulates over [0, duration]; `extra_events` are appended after the nine.
ScenarioResult runScenario(const Scenario& scenario,
                           const std::vector<EventFunction>& extra_events = {});

// CSV with header t,x,y,theta,v1,v2,v3,chi1,chi2,chi3,U1,U2,U3,N1,N2,N3,r2,r3,r4, one row per
// sample; written to a temporary file and renamed, parent directories created.
void writeSamplesCsv(const Scenario& scenario, const ScenarioResult& result,
                     const std::string& filename);

}  // namespace omniplan
