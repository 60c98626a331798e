// The radii of Theorems 2–4 are sufficient (‖U‖ < r_K ⇒ every N_i ≥ ε at every state the theorem
// covers) and tight (a U on the sphere and a covered state with some N_i = ε).
#include <catch2/catch.hpp>

#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/dynamics/model.hpp"
#include "test_support/random_vehicle.hpp"

using namespace omniplan;

namespace {
constexpr double kTight = 1e-9;

Vehicle vehicleNumber(std::mt19937& rng, int k) {
  return k == 0 ? Vehicle(paperSymmetricParams()) : test::randomVehicle(rng, test::cycleOptions(k));
}

// A voltage strictly inside the ball of radius r (r > 0), in a random direction.
Vec3 insideBall(std::mt19937& rng, double r) {
  return test::randomDirection(rng) * r * std::cbrt(test::uniform(rng, 0.0, 1.0)) * (1 - 1e-12);
}

// The wheel that attains the radius, and the voltage on the sphere that drives it to ε.
int worstWheel(const Vehicle& vehicle, const Vec3& minima) {
  Eigen::Index i;
  (minima.array() / vehicle.CNRowNorms().array()).minCoeff(&i);
  return static_cast<int>(i);
}
Vec3 boundaryVoltage(const Vehicle& vehicle, int wheel, double r) {
  const Vec3 c = vehicle.CN().row(wheel).transpose();
  return -r * c / c.norm();
}
}  // namespace

TEST_CASE("Theorem 2 is sufficient and tight", "[constraints][concise][sufficiency]") {
  std::mt19937 rng(71);
  int certified = 0;
  for (int k = 0; k < 15; ++k) {
    const Vehicle vehicle = vehicleNumber(rng, k);
    for (int s = 0; s < 40; ++s) {
      const Vec3 v = test::randomVelocity(rng, vehicle);
      const double margin = test::uniform(rng, 0.0, 2.0);
      const ReactionCondition condition(vehicle, margin);
      const double r = theorem2Radius(vehicle, v, margin);
      if (!(r > 0)) continue;
      ++certified;
      for (int u = 0; u < 10; ++u) CHECK(condition.minValue(v, insideBall(rng, r)) >= -kTight);
      const Vec3 f = condition.halfSpaceOffsets(v);
      const int i = worstWheel(vehicle, f);
      const Vec3 U = boundaryVoltage(vehicle, i, r);
      CHECK(U.norm() == Approx(r).epsilon(1e-14));
      CHECK(std::abs(condition.value(v, U)(i)) < kTight);
      CHECK(condition.minValue(v, U) >= -kTight);
    }
  }
  CHECK(certified > 300);
}

TEST_CASE("Theorem 3 is sufficient over the speed circle and tight at its minimiser",
          "[constraints][concise][sufficiency]") {
  std::mt19937 rng(72);
  int certified = 0;
  for (int k = 0; k < 15; ++k) {
    const Vehicle vehicle = vehicleNumber(rng, k);
    for (int s = 0; s < 40; ++s) {
      const double speed = test::uniform(rng, 0, 2.5), yaw_rate = test::uniform(rng, -6, 6);
      const double margin = test::uniform(rng, 0.0, 2.0);
      const ReactionCondition condition(vehicle, margin);
      const double r = theorem3Radius(vehicle, speed, yaw_rate, margin);
      if (!(r > 0)) continue;
      ++certified;
      for (int u = 0; u < 10; ++u) {
        const double angle = test::uniform(rng, -M_PI, M_PI);
        const Vec3 v(speed * std::cos(angle), speed * std::sin(angle), vehicle.lambda() * yaw_rate);
        CHECK(condition.minValue(v, insideBall(rng, r)) >= -kTight);
      }
      const int i = worstWheel(vehicle, theorem3WheelMinima(vehicle, speed, yaw_rate, margin));
      const Vec3 v = theorem3Minimizer(vehicle, i, speed, yaw_rate);
      const Vec3 U = boundaryVoltage(vehicle, i, r);
      CHECK(std::abs(condition.value(v, U)(i)) < kTight);
      CHECK(condition.minValue(v, U) >= -kTight);
    }
  }
  CHECK(certified > 300);
}

TEST_CASE("Theorem 4 is sufficient over the energy ellipsoid and tight at its minimiser",
          "[constraints][concise][sufficiency][theorem4]") {
  std::mt19937 rng(73);
  int certified = 0;
  for (int k = 0; k < 15; ++k) {
    const Vehicle vehicle = vehicleNumber(rng, k);
    const Theorem4Bound bound(vehicle);
    for (int s = 0; s < 40; ++s) {
      const double energy = kineticEnergy(vehicle, test::randomVelocity(rng, vehicle));
      const double margin = test::uniform(rng, 0.0, 2.0);
      const ReactionCondition condition(vehicle, margin);
      const double r = bound.radius(energy, margin);
      if (!(r > 0)) continue;
      ++certified;
      for (int u = 0; u < 10; ++u) {
        // A random state with exactly this kinetic energy.
        const Vec3 d = test::randomVelocity(rng, vehicle);
        const Vec3 v = d * std::sqrt(energy / kineticEnergy(vehicle, d));
        CHECK(condition.minValue(v, insideBall(rng, r)) >= -kTight);
      }
      const int i = worstWheel(vehicle, bound.wheelMinima(energy, margin));
      const Vec3 v = bound.minimizer(i, energy);
      CHECK(kineticEnergy(vehicle, v) == Approx(energy).epsilon(1e-12));
      const Vec3 U = boundaryVoltage(vehicle, i, r);
      CHECK(std::abs(condition.value(v, U)(i)) < kTight);
      CHECK(condition.minValue(v, U) >= -kTight);
    }
  }
  CHECK(certified > 300);
}
