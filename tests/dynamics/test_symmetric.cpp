// The symmetric vehicle (docs/model.md §6) computed by the general algorithm: the structure the paper's
// closed forms rest on (K diagonal, equal static loads, equal ‖c_i‖, 120° symmetry).
// The closed forms themselves are compared in tests/constraints/test_symmetric_closed_forms.cpp.
#include <catch2/catch.hpp>

#include "omniplan/dynamics/model.hpp"
#include "test_support/random_vehicle.hpp"

using namespace omniplan;

namespace {
// Rotation of the planar part of v by angle a (the third component, v3 = Λθ̇, is unchanged).
Vec3 rotatePlanar(const Vec3& v, double a) {
  return {std::cos(a) * v(0) - std::sin(a) * v(1), std::sin(a) * v(0) + std::cos(a) * v(1), v(2)};
}

// Wheel i takes the place of wheel i+1.
Vec3 shiftWheels(const Vec3& x) {
  return {x(2), x(0), x(1)};
}
}  // namespace

TEST_CASE("symmetric vehicle: K = diag(a, a, c), equal static loads and ‖c_i‖",
          "[dynamics][symmetric]") {
  std::mt19937 rng(7);
  for (int k = 0; k < 20; ++k) {
    const VehicleParams p = test::randomSymmetricParams(rng);
    const Vehicle vehicle(p);
    const double R = p.wheel_radius, spin = p.wheel_spin_inertia, rho = p.wheels[0].distance;
    const double a = p.mass + 3 * spin / (2 * R * R);
    const double c = 1 + 3 * spin * rho * rho / (p.yaw_inertia * R * R);
    const Mat3 K = Vec3(a, a, c).asDiagonal();
    CHECK((vehicle.kinetic() - K).cwiseAbs().maxCoeff() < 1e-12 * a);
    const Vec3 rest = vehicle.staticReactions();
    for (int i = 0; i < 3; ++i) {
      CHECK(rest(i) == Approx(p.mass * p.gravity / 3).epsilon(1e-12));
      CHECK(vehicle.CNRowNorms()(i) == Approx(vehicle.CNRowNorms()(0)).epsilon(1e-12));
    }
  }
}

TEST_CASE("symmetric vehicle: a 120° turn of the state permutes the wheels",
          "[dynamics][symmetric]") {
  std::mt19937 rng(8);
  for (int k = 0; k < 10; ++k) {
    const Vehicle vehicle(test::randomSymmetricParams(rng));
    for (int s = 0; s < 20; ++s) {
      const Vec3 v = test::randomVelocity(rng, vehicle), U = test::randomVoltage(rng);
      const Vec3 v_turned = rotatePlanar(v, 2 * M_PI / 3), U_turned = shiftWheels(U);
      const Vec3 N = reactions(vehicle, v, U);
      CHECK((reactions(vehicle, v_turned, U_turned) - shiftWheels(N)).norm() < 1e-10 * N.norm());
      const Vec3 a = vdot(vehicle, v, U);
      CHECK((vdot(vehicle, v_turned, U_turned) - rotatePlanar(a, 2 * M_PI / 3)).norm() <
            1e-10 * (1 + a.norm()));
    }
  }
}
