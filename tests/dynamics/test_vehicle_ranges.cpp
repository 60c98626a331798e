// Physical ranges checked at load (issue 12 finding 1): a vehicle whose parameters would make the
// derived matrices overflow or underflow is refused naming the field, and every vehicle that
// loads has finite derived constants and finite reactions at finite states.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <string>

#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/vehicle.hpp"

using namespace omniplan;

namespace {

std::string refusal(const VehicleParams& p) {
  try {
    Vehicle v(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("extreme parameters from the fuzz campaign are refused naming the field") {
  struct Case {
    const char* field;
    double VehicleParams::*member;
    double value;
  };
  const Case cases[] = {
      {"mass", &VehicleParams::mass, 1e300},
      {"mass", &VehicleParams::mass, 1e-300},
      {"com_height", &VehicleParams::com_height, 1e300},
      {"wheel_radius", &VehicleParams::wheel_radius, 1e-300},
      {"wheel_radius", &VehicleParams::wheel_radius, 1e300},
      {"motor_c1", &VehicleParams::motor_c1, 1e308},
      {"motor_c2", &VehicleParams::motor_c2, 1e308},
      {"wheel_spin_inertia", &VehicleParams::wheel_spin_inertia, 1e300},
      {"yaw_inertia", &VehicleParams::yaw_inertia, 1e-300},
      {"gravity", &VehicleParams::gravity, 1e300},
  };
  for (const Case& c : cases) {
    VehicleParams p = paperSymmetricParams();
    p.*(c.member) = c.value;
    INFO(c.field << " = " << c.value);
    const std::string msg = refusal(p);
    CHECK(msg.rfind(std::string("vehicle.") + c.field + ": must be in [", 0) == 0);
  }
  VehicleParams p = paperSymmetricParams();
  p.wheels[1].position_angle = 1e300;
  CHECK(refusal(p) == "vehicle.wheels[1].position_angle: must be in [-1e4, 1e4] rad");
}

TEST_CASE("the ends of the accepted ranges load, and zero keeps its own message") {
  VehicleParams p = paperSymmetricParams();
  p.mass = 1e-3;
  CHECK(refusal(p).empty());
  p.mass = 1e5;
  CHECK(refusal(p).empty());
  p.mass = 0;
  CHECK(refusal(p) == "vehicle.mass: must be positive");
  p = paperSymmetricParams();
  p.motor_c2 = 0;  // no back-EMF is allowed
  CHECK(refusal(p).empty());
}

TEST_CASE("every vehicle that loads across the ranges has finite derived constants") {
  // Log-uniform sampling over each accepted range, the corners included: either the vehicle is
  // refused with InputError, or reactions and v̇ are finite at a finite state.
  std::mt19937 rng(12);
  const auto logUniform = [&rng](double lo, double hi) {
    return std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(rng));
  };
  int loaded = 0;
  for (int k = 0; k < 4000; ++k) {
    VehicleParams p = paperSymmetricParams();
    const bool corner = k % 2 == 0;
    const auto pick = [&](double lo, double hi) {
      if (!corner) return logUniform(lo, hi);
      return std::uniform_int_distribution<int>(0, 1)(rng) ? lo : hi;
    };
    p.mass = pick(1e-3, 1e5);
    p.com_height = pick(1e-4, 100);
    p.wheel_radius = pick(1e-4, 100);
    p.yaw_inertia = pick(1e-8, 1e6);
    p.wheel_spin_inertia = pick(1e-12, 1e4);
    p.motor_c1 = pick(1e-6, 1e4);
    p.motor_c2 = pick(1e-6, 1e4);
    p.gravity = pick(1e-2, 1e3);
    const double d = pick(1e-4, 100);
    for (auto& w : p.wheels) w.distance = d;
    try {
      const Vehicle vehicle(p);
      ++loaded;
      const Vec3 v(0.3, -0.5, 0.2), U(10, -5, 3);
      INFO("vehicle " << k);
      CHECK(reactions(vehicle, v, U).allFinite());
      CHECK(vdot(vehicle, v, U).allFinite());
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).rfind("vehicle", 0) == 0);
    }
  }
  CHECK(loaded > 3000);
}
