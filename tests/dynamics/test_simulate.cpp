// The adaptive simulator: accuracy against closed forms and an independent fixed-step RK4,
// breakpoints of zero-order-hold tables, samples, and event location.
#include <catch2/catch.hpp>
#include <cmath>

#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/simulate.hpp"

using namespace omniplan;

namespace {

SimState stateOf(double x, double y, double theta, const Vec3& v) {
  SimState s = SimState::Zero();
  s << x, y, theta, v(0), v(1), v(2), 0, 0, 0;
  return s;
}

// Classic RK4 with a fixed step, U constant on the whole interval [t, t_end].
SimState rk4(const Vehicle& vehicle, SimState s, double t, double t_end, const ControlLaw& control,
             int steps) {
  const double h = (t_end - t) / steps;
  for (int k = 0; k < steps; ++k) {
    const double tk = t + k * h;
    // The control at the step's last stage is the one on this interval (left limit).
    const double t_last = std::nextafter(tk + h, tk);
    const SimState k1 = stateDerivative(vehicle, s, control(tk, s));
    const SimState s2 = s + 0.5 * h * k1;
    const SimState k2 = stateDerivative(vehicle, s2, control(tk + 0.5 * h, s2));
    const SimState s3 = s + 0.5 * h * k2;
    const SimState k3 = stateDerivative(vehicle, s3, control(tk + 0.5 * h, s3));
    const SimState s4 = s + h * k3;
    const SimState k4 = stateDerivative(vehicle, s4, control(t_last, s4));
    s += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return s;
}

double maxAbs(const SimState& a) {
  return a.cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("stateDerivative is (pose rate, vdot, Sigma v)", "[dynamics][simulate]") {
  const Vehicle vehicle(paperSymmetricParams());
  const Vec3 v(0.3, -0.5, 0.2), U(10, -5, 3);
  const double theta = 0.7;
  const SimState d = stateDerivative(vehicle, stateOf(1, 2, theta, v), U);
  // Inverse of the pseudovelocity definition (docs/model.md §2).
  REQUIRE(d(0) == Approx(v(0) * std::cos(theta) - v(1) * std::sin(theta)).epsilon(1e-14));
  REQUIRE(d(1) == Approx(v(0) * std::sin(theta) + v(1) * std::cos(theta)).epsilon(1e-14));
  REQUIRE(d(2) == Approx(v(2) / std::sqrt(vehicle.params().yaw_inertia)).epsilon(1e-14));
  REQUIRE((d.segment<3>(3) - Vec3(0.2767755192, 0.1461973010, 0.8238682120)).norm() < 1e-9);
  REQUIRE((d.segment<3>(6) - vehicle.sigma() * v).norm() < 1e-12);
}

TEST_CASE("U = 0 decay matches the closed form of the symmetric vehicle", "[dynamics][simulate]") {
  // Symmetric vehicle (docs/model.md §6): K = diag(a, a, c), ΣᵀΣ = diag(3/(2R²), 3/(2R²), 3ρ²/(Λ²R²)).
  // With U = 0 and v = (v1, 0, 0) or (0, 0, v3) the gyroscopic term vanishes and each
  // pseudovelocity decays exponentially.
  const VehicleParams p = paperSymmetricParams();
  const Vehicle vehicle(p);
  const double R = p.wheel_radius, rho = p.wheels[0].distance, L2 = p.yaw_inertia,
               l2 = p.wheel_spin_inertia, c2 = p.motor_c2, Lambda = std::sqrt(L2);
  const double a = p.mass + 3 * l2 / (2 * R * R);
  const double c = 1 + 3 * l2 * rho * rho / (L2 * R * R);
  const double k_translation = c2 * 3 / (2 * R * R) / a;
  const double k_rotation = c2 * 3 * rho * rho / (L2 * R * R) / c;

  SimulationOptions options;
  options.t_end = 3.0;
  options.sample_interval = 0.05;
  options.max_step = 0.5;

  SECTION("translation") {
    const double v0 = 1.5;
    const auto r = simulate(vehicle, stateOf(0, 0, 0, Vec3(v0, 0, 0)), 0.0,
                            constantControl(Vec3::Zero()), {}, options);
    REQUIRE(r.t.size() == 61);
    for (std::size_t k = 0; k < r.t.size(); ++k) {
      const double t = r.t[k], e = std::exp(-k_translation * t);
      INFO("t = " << t);
      REQUIRE(std::abs(r.states[k](3) - v0 * e) < 1e-9);
      REQUIRE(std::abs(r.states[k](0) - v0 / k_translation * (1 - e)) < 1e-9);
      REQUIRE(std::abs(r.states[k](1)) < 1e-12);
    }
  }
  SECTION("rotation") {
    const double v30 = 2.0;
    const auto r = simulate(vehicle, stateOf(0, 0, 0, Vec3(0, 0, v30)), 0.0,
                            constantControl(Vec3::Zero()), {}, options);
    for (std::size_t k = 0; k < r.t.size(); ++k) {
      const double t = r.t[k], e = std::exp(-k_rotation * t);
      INFO("t = " << t);
      REQUIRE(std::abs(r.states[k](5) - v30 * e) < 1e-9);
      REQUIRE(std::abs(r.states[k](2) - v30 / (Lambda * k_rotation) * (1 - e)) < 1e-9);
    }
  }
}

TEST_CASE("kinetic energy equals the work of the motors when c2 = 0", "[dynamics][simulate]") {
  // dT/dt = c1 Uᵀ χ̇ − c2 |χ̇|² (the gyroscopic term does no work). With c2 = 0 and constant U:
  // T(t) = c1 Uᵀ (χ(t) − χ(0)) at every sample, a closed form that involves every state.
  VehicleParams p = paperSymmetricParams();
  p.motor_c2 = 0;
  p.wheels[1].distance = 0.17;  // asymmetric, so that every coupling is present
  p.com_offset = 0.02;
  const Vehicle vehicle(p);
  const Vec3 U(-20, 30, -12);
  SimulationOptions options;
  options.t_end = 2.0;
  const auto r = simulate(vehicle, SimState::Zero(), 0.0, constantControl(U), {}, options);
  double worst = 0, largest = 0;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    const double T = kineticEnergy(vehicle, r.states[k].segment<3>(3));
    const double work = p.motor_c1 * U.dot(r.states[k].segment<3>(6));
    worst = std::max(worst, std::abs(T - work));
    largest = std::max(largest, T);
  }
  INFO("largest T = " << largest << " J, worst |T - work| = " << worst);
  REQUIRE(largest > 1.0);  // the vehicle really moves
  REQUIRE(worst < 1e-8 * largest);
}

TEST_CASE("agrees with an independent fixed-step RK4", "[dynamics][simulate]") {
  const Vehicle vehicle(paperSymmetricParams());
  const SimState start = stateOf(0.1, -0.2, 0.3, Vec3(0.2, -0.1, 0.4));
  const ControlLaw control = [](double t, const SimState& s) {
    // time- and state-dependent, smooth
    return Vec3(10 * std::sin(3 * t) - 5 * s(3), 8 * std::cos(2 * t), -6 + 4 * s(5));
  };
  SimulationOptions options;
  options.t_end = 1.5;
  const auto r = simulate(vehicle, start, 0.0, control, {}, options);
  const SimState reference = rk4(vehicle, start, 0.0, 1.5, control, 15000);
  INFO("difference " << maxAbs(r.states.back() - reference));
  REQUIRE(r.t.back() == 1.5);
  REQUIRE(maxAbs(r.states.back() - reference) < 1e-8);
  // A sample in the middle, read from the dense output.
  REQUIRE(r.t[70] == Approx(0.7).margin(1e-12));
  REQUIRE(maxAbs(r.states[70] - rk4(vehicle, start, 0.0, 0.7, control, 7000)) < 1e-8);
}

TEST_CASE("max_step and the sample grid are honoured", "[dynamics][simulate]") {
  const Vehicle vehicle(paperSymmetricParams());
  SimulationOptions options;
  options.t_end = 1.005;
  options.sample_interval = 0.01;
  options.max_step = 0.004;
  const auto r =
      simulate(vehicle, SimState::Zero(), 0.0, constantControl(Vec3(1, 2, 3)), {}, options);
  REQUIRE(r.steps >= static_cast<std::size_t>(std::ceil(1.005 / 0.004)));
  REQUIRE(r.t.size() == 102);  // 0, 0.01, …, 1.00, then t_end
  for (std::size_t k = 0; k + 1 < r.t.size(); ++k)
    REQUIRE(r.t[k] == Approx(0.01 * k).margin(1e-12));
  REQUIRE(r.t.back() == 1.005);
  REQUIRE(r.controls.size() == r.t.size());

  options.max_step = 1.0;  // a smooth solution then needs far fewer steps
  const auto coarse =
      simulate(vehicle, SimState::Zero(), 0.0, constantControl(Vec3(1, 2, 3)), {}, options);
  REQUIRE(coarse.steps < r.steps);
}

TEST_CASE("tableControl: zero-order hold and linear interpolation", "[dynamics][simulate]") {
  const std::vector<double> t = {0.0, 1.0, 3.0};
  const std::vector<Vec3> U = {Vec3(1, 2, 3), Vec3(-1, 0, 5), Vec3(4, 4, 4)};
  const SimState s = SimState::Zero();
  const ControlLaw hold = tableControl(t, U, true);
  REQUIRE(hold(-1.0, s) == U[0]);
  REQUIRE(hold(0.999, s) == U[0]);
  REQUIRE(hold(1.0, s) == U[1]);  // row k holds on [t_k, t_{k+1})
  REQUIRE(hold(std::nextafter(3.0, 0.0), s) == U[1]);
  REQUIRE(hold(3.0, s) == U[2]);
  REQUIRE(hold(10.0, s) == U[2]);
  const ControlLaw linear = tableControl(t, U, false);
  REQUIRE((linear(0.25, s) - (0.75 * U[0] + 0.25 * U[1])).norm() < 1e-14);
  REQUIRE((linear(2.0, s) - 0.5 * (U[1] + U[2])).norm() < 1e-14);
  REQUIRE(linear(-3.0, s) == U[0]);
  REQUIRE(linear(5.0, s) == U[2]);
  REQUIRE_THROWS_AS(tableControl({0.0, 0.0}, {U[0], U[1]}, true), InputError);
  REQUIRE_THROWS_AS(tableControl({0.0, 1.0}, {U[0]}, true), InputError);
  REQUIRE_THROWS_AS(tableControl({}, {}, false), InputError);
}

TEST_CASE("zero-order-hold table with breakpoints matches piecewise RK4", "[dynamics][simulate]") {
  const Vehicle vehicle(paperSymmetricParams());
  const std::vector<double> times = {0.0, 0.13, 0.4, 0.71, 1.0};
  const std::vector<Vec3> rows = {Vec3(-20, 30, -12), Vec3(15, -10, 25), Vec3(0, 0, 0),
                                  Vec3(-30, -30, 30), Vec3(5, 5, 5)};
  const ControlLaw table = tableControl(times, rows, true);
  SimulationOptions options;
  options.t_end = 1.2;
  options.breakpoints = times;
  const auto r = simulate(vehicle, SimState::Zero(), 0.0, table, {}, options);

  // Reference: RK4 on each piece with that piece's constant row.
  SimState reference = SimState::Zero();
  std::vector<double> ends = {0.13, 0.4, 0.71, 1.0, 1.2};
  double t = 0;
  for (std::size_t k = 0; k < ends.size(); ++k) {
    reference = rk4(vehicle, reference, t, ends[k], constantControl(rows[k]),
                    static_cast<int>(std::lround((ends[k] - t) / 1e-4)));
    t = ends[k];
  }
  INFO("difference " << maxAbs(r.states.back() - reference));
  REQUIRE(maxAbs(r.states.back() - reference) < 1e-8);
  // The sample at a breakpoint reports the new row.
  REQUIRE(r.t[40] == Approx(0.4).margin(1e-12));
  REQUIRE(r.controls[40] == rows[2]);
}

TEST_CASE("event location: a reaction linear in time", "[dynamics][simulate]") {
  // Tracking v_ref = (j t²/2, 0, 0): without rotation N depends on v only through the drag that
  // U compensates, so N is affine in v̇ = (j t, 0, 0), hence in t; its zero is known in closed
  // form from N at two times.
  const Vehicle vehicle(paperSymmetricParams());
  const double jerk = 2.0;
  auto v_ref = [jerk](double t) { return Vec3(0.5 * jerk * t * t, 0, 0); };
  auto vdot_ref = [jerk](double t) { return Vec3(jerk * t, 0, 0); };
  const ControlLaw control = trackingControl(vehicle, v_ref, vdot_ref, 5.0);
  auto N_ref = [&](double t) {
    return reactions(vehicle, v_ref(t), inverseDynamics(vehicle, v_ref(t), vdot_ref(t)));
  };
  const Vec3 N0 = N_ref(0), N1 = N_ref(1);
  std::vector<EventFunction> events;
  std::vector<double> expected;
  for (int i = 0; i < 3; ++i) {
    events.push_back(
        {"N" + std::to_string(i + 1), [&vehicle, i](double, const SimState& s, const Vec3& U) {
           return reactions(vehicle, s.segment<3>(3), U)(i);
         }});
    const double slope = N1(i) - N0(i);
    expected.push_back(slope < 0 ? -N0(i) / slope : -1.0);
  }
  // The linearity the test relies on.
  REQUIRE((N_ref(0.5) - 0.5 * (N0 + N1)).norm() < 1e-9);
  SimulationOptions options;
  options.t_end = 5.0;
  options.event_tolerance = 1e-9;
  const auto r = simulate(vehicle, SimState::Zero(), 0.0, control, events, options);
  int fired = 0;
  for (int i = 0; i < 3; ++i) {
    INFO("wheel " << i + 1 << " expected " << expected[i]);
    if (expected[i] > 0 && expected[i] < 5) {
      REQUIRE(r.first_event_time[i].has_value());
      REQUIRE(std::abs(*r.first_event_time[i] - expected[i]) < 1e-8);
      ++fired;
    } else {
      REQUIRE_FALSE(r.first_event_time[i].has_value());
    }
  }
  REQUIRE(fired >= 1);
  // Tracking from the exact initial state: the simulated v stays on the reference.
  REQUIRE((r.states.back().segment<3>(3) - v_ref(5.0)).norm() < 1e-7);
}

TEST_CASE("event location: crossing time of an exponential decay", "[dynamics][simulate]") {
  const Vehicle vehicle(paperSymmetricParams());
  const double v0 = 1.0;
  const SimState start = stateOf(0, 0, 0, Vec3(v0, 0, 0));
  // Measure the decay rate from the vehicle's own B^v (tested against §6 above).
  const double k = -vehicle.Bv()(0, 0);
  REQUIRE(k > 0);
  const double half_life = std::log(2.0) / k;
  std::vector<EventFunction> events = {
      {"half", [v0](double, const SimState& s, const Vec3&) { return s(3) - 0.5 * v0; }},
      {"never", [](double, const SimState& s, const Vec3&) { return s(3) + 1.0; }},
      {"at_start", [](double, const SimState&, const Vec3&) { return 0.0; }}};
  SimulationOptions options;
  options.t_end = 1.5 * half_life;
  options.max_step = 1.0;
  const auto r = simulate(vehicle, start, 0.0, constantControl(Vec3::Zero()), events, options);
  REQUIRE(r.first_event_time[0].has_value());
  REQUIRE(std::abs(*r.first_event_time[0] - half_life) < 2e-7);
  REQUIRE_FALSE(r.first_event_time[1].has_value());
  REQUIRE(r.first_event_time[2] == 0.0);
}

TEST_CASE("a sign change shorter than a step is caught", "[dynamics][simulate]") {
  // At rest with U = 0 the state is constant, so the steps grow to max_step = 1 s; g is negative
  // only on [1.35, 1.65], narrower than a step.
  const Vehicle vehicle(paperSymmetricParams());
  std::vector<EventFunction> events = {
      {"window", [](double t, const SimState&, const Vec3&) { return std::abs(t - 1.5) - 0.15; }}};
  SimulationOptions options;
  options.t_end = 4.0;
  options.max_step = 1.0;
  options.sample_interval = 1.0;
  const auto r =
      simulate(vehicle, SimState::Zero(), 0.0, constantControl(Vec3::Zero()), events, options);
  INFO("steps " << r.steps);
  REQUIRE(r.steps < 12);  // steps really are long
  REQUIRE(r.first_event_time[0].has_value());
  REQUIRE(std::abs(*r.first_event_time[0] - 1.35) < 1e-6);
}

TEST_CASE("an event at a zero-order-hold jump fires at the breakpoint", "[dynamics][simulate]") {
  const Vehicle vehicle(paperSymmetricParams());
  const ControlLaw table = tableControl({0.0, 0.37}, {Vec3(1, 1, 1), Vec3(50, 50, 50)}, true);
  std::vector<EventFunction> events = {
      {"U_large", [](double, const SimState&, const Vec3& U) { return 10.0 - U(0); }}};
  SimulationOptions options;
  options.t_end = 1.0;
  options.breakpoints = {0.0, 0.37};
  const auto r = simulate(vehicle, SimState::Zero(), 0.0, table, events, options);
  REQUIRE(r.first_event_time[0] == 0.37);
}

TEST_CASE("stop_at_first_event ends the run at the event", "[dynamics][simulate]") {
  const Vehicle vehicle(paperSymmetricParams());
  std::vector<EventFunction> events = {
      {"first", [](double t, const SimState&, const Vec3&) { return 0.4321 - t; }},
      {"later", [](double t, const SimState&, const Vec3&) { return 0.6 - t; }}};
  SimulationOptions options;
  options.t_end = 1.0;
  options.stop_at_first_event = true;
  const auto r =
      simulate(vehicle, SimState::Zero(), 0.0, constantControl(Vec3(3, -2, 1)), events, options);
  REQUIRE(r.first_event_time[0].has_value());
  REQUIRE(*r.first_event_time[0] == Approx(0.4321).margin(1e-7));
  REQUIRE_FALSE(r.first_event_time[1].has_value());
  REQUIRE(r.t.back() == *r.first_event_time[0]);
  REQUIRE(r.t[r.t.size() - 2] == Approx(0.43).margin(1e-12));
}

TEST_CASE("invalid simulation options are rejected", "[dynamics][simulate]") {
  const Vehicle vehicle(paperSymmetricParams());
  SimulationOptions options;
  options.t_end = 0.0;
  REQUIRE_THROWS_AS(
      simulate(vehicle, SimState::Zero(), 0.0, constantControl(Vec3::Zero()), {}, options),
      InputError);
  options.t_end = 1.0;
  options.max_step = 0;
  REQUIRE_THROWS_AS(
      simulate(vehicle, SimState::Zero(), 0.0, constantControl(Vec3::Zero()), {}, options),
      InputError);
}

TEST_CASE("breakpoints reached by round-off of the step times add no extra step",
          "[dynamics][simulate]") {
  // Breakpoints built by repeated addition (0.035000000000000003, ...) used to make the
  // integrator take one step too many at a segment end; constant U must not depend on them.
  const Vehicle vehicle(paperSymmetricParams());
  const Vec3 U(36.72, 2.53, -31.66);
  SimulationOptions options;
  options.t_end = 0.05;
  options.sample_interval = 1e-3;
  options.max_step = 1e-3;
  const SimState plain =
      simulate(vehicle, SimState::Zero(), 0, constantControl(U), {}, options).states.back();
  for (double t = 0; t <= 0.05 + 1e-12; t += 0.005) options.breakpoints.push_back(t);
  const SimulationResult with_breaks =
      simulate(vehicle, SimState::Zero(), 0, constantControl(U), {}, options);
  REQUIRE(with_breaks.t.back() == Approx(0.05));
  REQUIRE(maxAbs(with_breaks.states.back() - plain) < 1e-9);
}
