// Per-state evaluation cost: reactions with both Jacobians, v̇ with its Jacobian, traction with
// its Jacobians, and the concise radii of Theorems 2–4. Inputs change every call (a table of
// random states cycled through), results go through doNotOptimize; medians over repetitions.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/model.hpp"
#include "timing.hpp"

using namespace omniplan;
using namespace omniplan::timing;

namespace {

struct Inputs {
  std::vector<Vec3> v, U;
  std::vector<double> speed, yaw_rate, energy;
};

Inputs randomInputs(const Vehicle& vehicle, std::mt19937& rng, int count) {
  std::uniform_real_distribution<double> speed(-2.0, 2.0), yaw(-6.0, 6.0), volt(-24.0, 24.0);
  Inputs in;
  for (int k = 0; k < count; ++k) {
    const Vec3 v(speed(rng), speed(rng), vehicle.lambda() * yaw(rng));
    in.v.push_back(v);
    in.U.emplace_back(volt(rng), volt(rng), volt(rng));
    in.speed.push_back(std::hypot(v(0), v(1)));
    in.yaw_rate.push_back(v(2) / vehicle.lambda());
    in.energy.push_back(kineticEnergy(vehicle, v));
  }
  return in;
}

// The paper's symmetric vehicle with Δ ≠ 0 and a turned axle: a generic (non-hard) Theorem 4 case.
VehicleParams genericParams() {
  VehicleParams p = paperSymmetricParams();
  p.name = "paper_symmetric_offset";
  p.com_offset = 0.02;
  p.wheels[1].axle_angle += 0.2;
  p.wheels[2].roller_angle = kPi / 4;
  return p;
}

void measureVehicle(const Vehicle& vehicle) {
  std::mt19937 rng(1);
  constexpr int kCount = 1024;  // power of two: the index wraps with a mask
  const Inputs in = randomInputs(vehicle, rng, kCount);
  const Theorem4Bound bound(vehicle);
  unsigned k = 0;
  auto next = [&k] { return (k++) & (kCount - 1); };
  std::printf("vehicle %s\n", vehicle.params().name.c_str());

  printFigure("  reactions N", measurePerCall([&] {
                const unsigned i = next();
                doNotOptimize(reactions(vehicle, in.v[i], in.U[i]));
              }),
              1e9, "ns");
  printFigure("  reactionsWithJacobian (N, dN/dv, dN/dU)", measurePerCall([&] {
                const unsigned i = next();
                Mat3 dv, dU;
                const Vec3 N = reactionsWithJacobian(vehicle, in.v[i], in.U[i], dv, dU);
                doNotOptimize(N);
                doNotOptimize(dv);
                doNotOptimize(dU);
              }),
              1e9, "ns");
  printFigure("  vdot + vdotJacobian", measurePerCall([&] {
                const unsigned i = next();
                Mat3 dv, dU;
                const Vec3 a = vdot(vehicle, in.v[i], in.U[i]);
                vdotJacobian(vehicle, in.v[i], dv, dU);
                doNotOptimize(a);
                doNotOptimize(dv);
                doNotOptimize(dU);
              }),
              1e9, "ns");
  printFigure("  tractionWithJacobian (F, dF/dv, dF/dU)", measurePerCall([&] {
                const unsigned i = next();
                Mat3 dv, dU;
                const Vec3 F = tractionWithJacobian(vehicle, in.v[i], in.U[i], dv, dU);
                doNotOptimize(F);
                doNotOptimize(dv);
                doNotOptimize(dU);
              }),
              1e9, "ns");
  printFigure("  theorem2Radius", measurePerCall([&] {
                const unsigned i = next();
                doNotOptimize(theorem2Radius(vehicle, in.v[i], 0.1));
              }),
              1e9, "ns");
  printFigure("  theorem3Radius", measurePerCall([&] {
                const unsigned i = next();
                doNotOptimize(theorem3Radius(vehicle, in.speed[i], in.yaw_rate[i], 0.1));
              }),
              1e9, "ns");
  printFigure("  Theorem4Bound::radius (3 wheels)", measurePerCall([&] {
                const unsigned i = next();
                doNotOptimize(bound.radius(in.energy[i], 0.1));
              }),
              1e9, "ns");
  printFigure("  Theorem4Bound constructor (once per vehicle)", measurePerCall([&] {
                const Theorem4Bound b(vehicle);
                doNotOptimize(b);
              }),
              1e9, "ns");
}

}  // namespace

int main() {
  measureVehicle(Vehicle(paperSymmetricParams()));  // Theorem 4: hard case above H*
  measureVehicle(Vehicle(genericParams()));         // Theorem 4: generic case
  return 0;
}
