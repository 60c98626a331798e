// Per-state evaluation cost: reactions with both Jacobians, v̇ with its Jacobian, traction with
// its Jacobians, and the concise radii of Theorems 2–4. Inputs change every call (a table of
// random states cycled through), results go through doNotOptimize; medians over repetitions.
// Also the occupancy-grid distance field: its construction and one value() (with gradient and
// Hessian) at random points and along a path.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/constraints/distance_field.hpp"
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

// A width × height grid with `count` random blocked rectangles of 1 to 40 cells a side.
std::vector<std::uint8_t> randomRectangles(int width, int height, int count, std::mt19937& rng) {
  std::vector<std::uint8_t> blocked(static_cast<std::size_t>(width) * height, 0);
  std::uniform_int_distribution<int> x(0, width - 1), y(0, height - 1), side(1, 40);
  for (int r = 0; r < count; ++r) {
    const int x0 = x(rng), y0 = y(rng), w = side(rng), h = side(rng);
    for (int cy = y0; cy < std::min(height, y0 + h); ++cy)
      for (int cx = x0; cx < std::min(width, x0 + w); ++cx)
        blocked[static_cast<std::size_t>(cy) * width + cx] = 1;
  }
  return blocked;
}

void measureDistanceField() {
  std::printf("distance field (5 cm cells, 800 random blocked rectangles)\n");
  std::mt19937 rng(3);
  const double cell_m = 0.05;
  const Eigen::Vector2d origin_m(-25, -42.5);
  const std::vector<std::uint8_t> slam_sized = randomRectangles(1006, 1674, 800, rng);
  printFigure("  DistanceField constructor, 1006 x 1674",
              measureEach(
                  [&] {
                    const DistanceField field(1006, 1674, cell_m, origin_m, slam_sized);
                    doNotOptimize(field.errorBound());
                  },
                  7),
              1e3, "ms");
  const DistanceField field(1000, 1700, cell_m, origin_m, randomRectangles(1000, 1700, 800, rng));
  // 2^16 points: their nodes (≈ 30 MB of cache lines) do not stay in cache between passes.
  constexpr int kPoints = 1 << 16;
  const Eigen::Vector2d size_m(1000 * cell_m, 1700 * cell_m);
  std::uniform_real_distribution<double> unit(0, 1), step(-0.02, 0.02);
  std::vector<Eigen::Vector2d> random_points, path_points;
  Eigen::Vector2d walker = origin_m + 0.5 * size_m;
  for (int k = 0; k < kPoints; ++k) {
    random_points.push_back(origin_m + Eigen::Vector2d(unit(rng), unit(rng)).cwiseProduct(size_m));
    // A random walk of 2 cm steps, kept inside the grid: the coherent queries of a planner.
    walker += Eigen::Vector2d(step(rng), step(rng));
    walker = walker.cwiseMax(origin_m).cwiseMin(origin_m + size_m);
    path_points.push_back(walker);
  }
  unsigned k = 0;
  auto next = [&k] { return (k++) & (kPoints - 1); };
  printFigure("  DistanceField::value, random points",
              measurePerCall([&] { doNotOptimize(field.value(random_points[next()])); }), 1e9,
              "ns");
  printFigure("  DistanceField::value, along a path",
              measurePerCall([&] { doNotOptimize(field.value(path_points[next()])); }), 1e9, "ns");
}

}  // namespace

int main() {
  measureVehicle(Vehicle(paperSymmetricParams()));  // Theorem 4: hard case above H*
  measureVehicle(Vehicle(genericParams()));         // Theorem 4: generic case
  measureDistanceField();
  return 0;
}
