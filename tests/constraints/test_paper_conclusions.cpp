// The paper's Conclusions 1–4 (§4.1, docs/design.md §2), each checked over a sweep of the
// parameter it speaks of, on the general model (not the symmetric closed forms). Each test fails
// if its trend is reversed or its invariance broken (docs/design.md names the mutations tried).
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <vector>

#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/vehicle.hpp"

using namespace omniplan;

namespace {

// n evenly spaced values of [lo, hi], as `omniplan sweep --param NAME=lo:hi:n` takes them.
std::vector<double> sweepValues(double lo, double hi, int n) {
  std::vector<double> x;
  for (int k = 0; k < n; ++k) x.push_back(lo + (hi - lo) * k / (n - 1));
  return x;
}

// States of the physical motion (v1, v2 [m/s], ω = θ̇ [rad/s]) and voltages spread over the box.
struct Probe {
  double v1, v2, yaw_rate;
  Vec3 U;
};
const Probe kProbes[] = {
    {0.0, 0.0, 0.0, {5, -3, 2}},  {0.8, -0.3, 0.0, {0, 0, 0}},    {-0.5, 1.2, 2.0, {-4, 6, 1}},
    {1.5, 0.4, -3.0, {8, -8, 8}}, {0.2, -1.1, 6.0, {-10, -2, 7}},
};

Vec3 reactionsAt(const Vehicle& vehicle, const Probe& s, bool with_rotation = true) {
  const Vec3 v(s.v1, s.v2, with_rotation ? vehicle.lambda() * s.yaw_rate : 0.0);  // v3 = Λ ω
  return reactions(vehicle, v, s.U);
}

// The largest relative change of N over the sweep, at every probe.
double reactionSpread(const std::function<VehicleParams(double)>& vehicle_at,
                      const std::vector<double>& values, bool with_rotation) {
  double spread = 0;
  for (const Probe& s : kProbes) {
    const Vec3 first = reactionsAt(Vehicle(vehicle_at(values.front())), s, with_rotation);
    for (double x : values) {
      const Vec3 N = reactionsAt(Vehicle(vehicle_at(x)), s, with_rotation);
      spread = std::max(spread, (N - first).cwiseAbs().maxCoeff() / first.cwiseAbs().maxCoeff());
    }
  }
  return spread;
}

// Strictly increasing (sign +1) or decreasing (−1) along the sweep.
bool strictlyMonotone(const std::vector<double>& y, int sign) {
  for (std::size_t k = 1; k < y.size(); ++k)
    if (!(sign * (y[k] - y[k - 1]) > 0)) return false;
  return true;
}

}  // namespace

TEST_CASE("Conclusion 1: a symmetric vehicle's reactions do not depend on Lambda^2",
          "[conclusions]") {
  auto with_yaw_inertia = [](double yaw_inertia) {
    VehicleParams p = paperSymmetricParams();
    p.yaw_inertia = yaw_inertia;
    return p;
  };
  const std::vector<double> values = sweepValues(0.005, 0.5, 10);  // Λ² [kg m²]
  CHECK(reactionSpread(with_yaw_inertia, values, true) < 1e-12);
  // Not vacuous: with its centre of mass off the wheel base's centre the vehicle's do.
  auto offset = [&](double yaw_inertia) {
    VehicleParams p = with_yaw_inertia(yaw_inertia);
    p.com_offset = 0.04;
    return p;
  };
  CHECK(reactionSpread(offset, values, true) > 1e-3);
}

TEST_CASE("Conclusion 2: with h = R and no rotation they do not depend on lambda^2",
          "[conclusions]") {
  auto with_spin_inertia = [](double com_height) {
    return [com_height](double spin_inertia) {
      VehicleParams p = paperSymmetricParams();
      p.com_height = com_height;
      p.wheel_spin_inertia = spin_inertia;
      return p;
    };
  };
  const std::vector<double> values = sweepValues(1e-5, 5e-3, 10);  // λ² [kg m²]
  const double R = paperSymmetricParams().wheel_radius;
  CHECK(reactionSpread(with_spin_inertia(R), values, false) < 1e-12);
  // Either condition matters: rotation at h = R, or h ≠ R without rotation.
  CHECK(reactionSpread(with_spin_inertia(R), values, true) > 1e-3);
  CHECK(reactionSpread(with_spin_inertia(2 * R), values, false) > 1e-3);
}

TEST_CASE("Conclusion 3: heavier, wider, lower or less back-EMF loosens the voltage limit",
          "[conclusions]") {
  // The admissible voltage radius: Theorem 3's r_3 at a speed and yaw rate (the paper's (4.10)),
  // and Theorem 2's r_2 moving backwards towards wheel 1 without rotation (Corollary 6's worst
  // motion for N_1; with rotation another wheel can be the worst, and its N grows with c2).
  const double speed = 1.0, yaw_rate = 2.0, margin = 1.0;
  auto radii = [&](const std::function<void(VehicleParams&, double)>& set,
                   const std::vector<double>& values) {
    std::vector<double> r3, r2;
    for (double x : values) {
      VehicleParams p = paperSymmetricParams();
      set(p, x);
      const Vehicle vehicle(p);
      r3.push_back(theorem3Radius(vehicle, speed, yaw_rate, margin));
      const double a = p.wheels[0].position_angle + M_PI;  // towards −QP_1
      r2.push_back(
          theorem2Radius(vehicle, Vec3(speed * std::cos(a), speed * std::sin(a), 0.0), margin));
    }
    return std::make_pair(r3, r2);
  };
  struct Trend {
    const char* parameter;
    std::function<void(VehicleParams&, double)> set;
    std::vector<double> values;
    int sign;  // +1: the radius grows with the parameter
  };
  const Trend trends[] = {
      {"mass", [](VehicleParams& p, double x) { p.mass = x; }, sweepValues(1, 20, 10), +1},
      {"wheels.distance",
       [](VehicleParams& p, double x) {
         for (WheelParams& w : p.wheels) w.distance = x;
       },
       sweepValues(0.08, 0.3, 10), +1},
      {"com_height", [](VehicleParams& p, double x) { p.com_height = x; },
       sweepValues(0.06, 0.5, 10), -1},
      {"motor_c2", [](VehicleParams& p, double x) { p.motor_c2 = x; }, sweepValues(0, 2e-3, 10),
       -1},
  };
  for (const Trend& t : trends) {
    const auto [r3, r2] = radii(t.set, t.values);
    INFO(t.parameter << ": r3 from " << r3.front() << " to " << r3.back() << " V, r2 from "
                     << r2.front() << " to " << r2.back() << " V");
    CHECK(strictlyMonotone(r3, t.sign));
    CHECK(strictlyMonotone(r2, t.sign));
  }
}

TEST_CASE("Conclusion 4: with the motors off, more speed allows less yaw rate", "[conclusions]") {
  // U = 0: N_i = f_i(v). The largest |ω| with every N_i ≥ ε at speed v_S in the worst direction
  // (Theorem 3's minimum over the speed circle is exact for the condition at U = 0), by bisection.
  const Vehicle vehicle(paperSymmetricParams());
  const double margin = 1.0;
  auto safe = [&](double speed, double yaw_rate) {
    return theorem3WheelMinima(vehicle, speed, yaw_rate, margin).minCoeff() >= 0;
  };
  auto max_yaw_rate = [&](double speed) {
    double lo = 0, hi = 1e3;
    REQUIRE(safe(speed, lo));
    REQUIRE_FALSE(safe(speed, hi));
    for (int k = 0; k < 80; ++k) (safe(speed, (lo + hi) / 2) ? lo : hi) = (lo + hi) / 2;
    return lo;
  };
  std::vector<double> allowed;
  for (double speed : sweepValues(1, 20, 10)) allowed.push_back(max_yaw_rate(speed));
  INFO("max yaw rate from " << allowed.front() << " to " << allowed.back() << " rad/s");
  CHECK(strictlyMonotone(allowed, -1));
  // And vice versa: more yaw rate allows less speed.
  auto max_speed = [&](double yaw_rate) {
    double lo = 0, hi = 1e4;
    for (int k = 0; k < 80; ++k) (safe((lo + hi) / 2, yaw_rate) ? lo : hi) = (lo + hi) / 2;
    return lo;
  };
  std::vector<double> speeds;
  for (double yaw_rate : sweepValues(0, 20, 10)) speeds.push_back(max_speed(yaw_rate));
  CHECK(strictlyMonotone(speeds, -1));
}
