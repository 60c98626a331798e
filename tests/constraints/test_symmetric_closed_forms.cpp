// The general algorithm on symmetric vehicles (random scalar parameters) against the paper's
// closed forms (docs/model.md §6): N, ‖c_i‖, Corollary 3 and Corollary 4 in both regimes.
#include <catch2/catch.hpp>

#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/dynamics/model.hpp"
#include "test_support/random_vehicle.hpp"

using namespace omniplan;

TEST_CASE("symmetric closed forms: N and ‖c_i‖", "[constraints][symmetric]") {
  std::mt19937 rng(61);
  for (int k = 0; k < 20; ++k) {
    const VehicleParams p = k == 0 ? paperSymmetricParams() : test::randomSymmetricParams(rng);
    const Vehicle vehicle(p);
    for (int i = 0; i < 3; ++i)
      CHECK(vehicle.CNRowNorms()(i) == Approx(symmetric::controlRowNorm(p)).epsilon(1e-12));
    for (int s = 0; s < 30; ++s) {
      const Vec3 v = test::randomVelocity(rng, vehicle), U = test::randomVoltage(rng);
      const Vec3 N = reactions(vehicle, v, U);
      INFO("vehicle " << k << " v = " << v.transpose() << " U = " << U.transpose());
      CHECK((symmetric::reactions(p, v, U) - N).norm() < 1e-10 * (1 + N.norm()));
    }
  }
}

TEST_CASE("symmetric closed forms: Corollary 3", "[constraints][symmetric]") {
  std::mt19937 rng(62);
  for (int k = 0; k < 20; ++k) {
    const VehicleParams p = k == 0 ? paperSymmetricParams() : test::randomSymmetricParams(rng);
    const Vehicle vehicle(p);
    for (int s = 0; s < 30; ++s) {
      const double speed = test::uniform(rng, 0, 3), yaw_rate = test::uniform(rng, -8, 8);
      const double margin = test::uniform(rng, 0, 2);
      const double closed = symmetric::theorem3WheelMinimum(p, speed, yaw_rate, margin);
      const Vec3 V = theorem3WheelMinima(vehicle, speed, yaw_rate, margin);
      for (int i = 0; i < 3; ++i) CHECK(V(i) == Approx(closed).epsilon(1e-11));
    }
  }
}

TEST_CASE("symmetric closed forms: Corollary 4 in both regimes", "[constraints][symmetric]") {
  std::mt19937 rng(63);
  int below = 0, above = 0;
  for (int k = 0; k < 20; ++k) {
    const VehicleParams p = k == 0 ? paperSymmetricParams() : test::randomSymmetricParams(rng);
    const Vehicle vehicle(p);
    const Theorem4Bound bound(vehicle);
    const double h_star = symmetric::energySwitch(p);
    // H* separates the regimes: the closed form is continuous there.
    const double left = symmetric::theorem4WheelMinimum(p, h_star * (1 - 1e-9), 0);
    const double right = symmetric::theorem4WheelMinimum(p, h_star * (1 + 1e-9), 0);
    CHECK(left == Approx(right).epsilon(1e-8));
    for (int s = 0; s < 30; ++s) {
      // Log-uniform energies from H*/100 to 1000 H*, so both regimes are well covered.
      const double energy = h_star * std::pow(10.0, test::uniform(rng, -2, 3));
      const double margin = test::uniform(rng, 0, 2);
      (energy < h_star ? below : above) += 1;
      const double closed = symmetric::theorem4WheelMinimum(p, energy, margin);
      const Vec3 H = bound.wheelMinima(energy, margin);
      INFO("vehicle " << k << " energy " << energy << " H* " << h_star);
      for (int i = 0; i < 3; ++i) CHECK(std::abs(H(i) - closed) < 1e-11 * (1 + std::abs(closed)));
      CHECK(bound.radius(energy, margin) ==
            Approx(closed / symmetric::controlRowNorm(p)).epsilon(1e-10));
    }
  }
  CHECK(below > 100);
  CHECK(above > 100);
}
