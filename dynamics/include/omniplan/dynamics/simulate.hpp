#pragma once
// Adaptive, error-controlled simulation (Boost.Odeint dense-output Dormand–Prince 5(4)) of the
// full state (x, y, θ, v1, v2, v3, χ1, χ2, χ3) with event location on the dense output.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

// (x, y, θ, v1, v2, v3, χ1, χ2, χ3)
using SimState = Eigen::Matrix<double, 9, 1>;

// Voltages as a function of time and state.
using ControlLaw = std::function<Vec3(double t, const SimState& state)>;

// An event fires the first time g goes from > 0 to ≤ 0 (or at t0 if g(t0) ≤ 0).
struct EventFunction {
  std::string name;
  std::function<double(double t, const SimState& state, const Vec3& U)> g;
};

struct SimulationOptions {
  double t_end = 1.0;
  double abs_tol = 1e-10;
  double rel_tol = 1e-10;
  double max_step = 0.01;         // s; the integrator never steps further
  double sample_interval = 0.01;  // s; samples at t0 + k·interval (and t_end)
  double event_tolerance = 1e-7;  // s; events are located to this
  // Times where the control law is discontinuous (steps stop there).
  std::vector<double> breakpoints;
  bool stop_at_first_event = false;
  // Work bounds (every loop ends): at most this many accepted steps, and samples.
  std::size_t max_steps = 10'000'000;
  std::size_t max_samples = 10'000'000;
};

// A run that cannot be completed: more steps or samples than the options allow, or a state that
// became non-finite. Callers that know which input caused it rethrow it as an InputError.
class SimulationError : public std::runtime_error {
 public:
  enum class Kind { kTooManySteps, kTooManySamples, kNonFinite };
  SimulationError(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

struct SimulationResult {
  std::vector<double> t;                                // sample times
  std::vector<SimState> states;                         // at the samples
  std::vector<Vec3> controls;                           // U at the samples
  std::vector<std::optional<double>> first_event_time;  // per EventFunction, in order given
  std::size_t steps = 0;                                // accepted integrator steps
};

// Right-hand side of the full state for a given U.
SimState stateDerivative(const Vehicle& vehicle, const SimState& state, const Vec3& U);

SimulationResult simulate(const Vehicle& vehicle, const SimState& initial, double t0,
                          const ControlLaw& control, const std::vector<EventFunction>& events,
                          const SimulationOptions& options);

// ---- Control laws ----
ControlLaw constantControl(const Vec3& U);
// A time table of U; linear interpolation between rows (zero_order_hold = false) or hold of
// row k on [t_k, t_{k+1}) (zero_order_hold = true); held constant outside the table.
ControlLaw tableControl(std::vector<double> t, std::vector<Vec3> U, bool zero_order_hold);
// Inverse-dynamics tracking of v_ref(t): U = ID(v_ref, v̇_ref + gain (v_ref − v)).
ControlLaw trackingControl(const Vehicle& vehicle, std::function<Vec3(double)> v_ref,
                           std::function<Vec3(double)> vdot_ref, double gain);

}  // namespace omniplan
