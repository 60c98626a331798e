// The largest straight acceleration from rest against a brute force written here from
// docs/model.md §3–4 alone: at rest U = (c1 Σᵀ)⁻¹ K v̇, N = C^N U + D^N g and
// F_i = (c1 U_i − λ² (Σ v̇)_i) / (R sin γ_i), bisected on a per direction; and against the exact
// minimum over directions that the rows' linearity in v̇ gives (each row g = g0 + a gᵀ(cos ψ,
// sin ψ) is least at a = g0 / |g|).
#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "omniplan/profile/straight_acceleration.hpp"
#include "planner/profile/profile_fixtures.hpp"
#include "test_support/random_vehicle.hpp"

using namespace omniplan;
using test::limitsWith;

namespace {

// Every constraint value at rest with v̇ = a (cos ψ, sin ψ, 0); all ≥ 0 when admissible.
std::vector<double> restRows(const Vehicle& vehicle, const ProfileLimits& limits, double accel,
                             double direction) {
  const VehicleParams& p = vehicle.params();
  const Vec3 vdot(accel * std::cos(direction), accel * std::sin(direction), 0.0);
  const Mat3 c1_sigma_t = p.motor_c1 * vehicle.sigma().transpose();
  const Vec3 U = c1_sigma_t.lu().solve(vehicle.kinetic() * vdot);
  const Vec3 N = vehicle.CN() * U + vehicle.DN() * p.gravity;
  const Vec3 chi_ddot = vehicle.sigma() * vdot;
  std::vector<double> rows;
  for (int i = 0; i < 3; ++i) {
    rows.push_back(N(i) - limits.reaction_margin);
    rows.push_back(limits.voltage_limit - std::abs(U(i)));
    if (limits.friction) {
      const double F = (p.motor_c1 * U(i) - p.wheel_spin_inertia * chi_ddot(i)) /
                       (p.wheel_radius * std::sin(p.wheels[i].roller_angle));
      rows.push_back(*limits.friction * N(i) - std::abs(F));
    }
  }
  return rows;
}

bool admissible(const Vehicle& vehicle, const ProfileLimits& limits, double accel, double dir) {
  for (double g : restRows(vehicle, limits, accel, dir))
    if (g < 0) return false;
  return true;
}

// The largest admissible a along ψ (the admissible set of a is an interval containing 0).
double bisectedAcceleration(const Vehicle& vehicle, const ProfileLimits& limits, double dir) {
  double lo = 0, hi = 1;
  while (admissible(vehicle, limits, hi, dir)) hi *= 2;
  for (int k = 0; k < 200 && hi - lo > 1e-13 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (admissible(vehicle, limits, mid, dir) ? lo : hi) = mid;
  }
  return lo;
}

// min over ψ in closed form: the rows with |U_i| split into ±U_i are each g0 + a (gx cos ψ +
// gy sin ψ), least over ψ at a = g0 / |(gx, gy)|. The signed rows come from restRows by
// differences (U, N and F are linear in a): with ±, g(a) = g0 − a |…| is the worse sign.
double exactMinimum(const Vehicle& vehicle, const ProfileLimits& limits) {
  // Signed values: N_i − ε, U_i, F_i and N_i (for μN_i ∓ F_i) at unit v̇ along ξ and η.
  auto signedRows = [&](double ax, double ay) {
    const VehicleParams& p = vehicle.params();
    const Vec3 vdot(ax, ay, 0.0);
    const Vec3 U = (p.motor_c1 * vehicle.sigma().transpose()).lu().solve(vehicle.kinetic() * vdot);
    const Vec3 dN = vehicle.CN() * U;
    const Vec3 chi_ddot = vehicle.sigma() * vdot;
    std::vector<double> out;
    for (int i = 0; i < 3; ++i) {
      const double F = (p.motor_c1 * U(i) - p.wheel_spin_inertia * chi_ddot(i)) /
                       (p.wheel_radius * std::sin(p.wheels[i].roller_angle));
      out.insert(out.end(), {dN(i), U(i), F});
    }
    return out;
  };
  const std::vector<double> gx = signedRows(1, 0), gy = signedRows(0, 1);
  const Vec3 N0 = vehicle.DN() * vehicle.params().gravity;
  double best = std::numeric_limits<double>::infinity();
  auto row = [&](double g0, double x, double y) {
    const double norm = std::hypot(x, y);
    if (norm > 0) best = std::min(best, g0 / norm);
  };
  for (int i = 0; i < 3; ++i) {
    const double nx = gx[3 * i], ny = gy[3 * i];
    const double ux = gx[3 * i + 1], uy = gy[3 * i + 1];
    const double fx = gx[3 * i + 2], fy = gy[3 * i + 2];
    row(N0(i) - limits.reaction_margin, nx, ny);  // N_i ≥ ε
    row(limits.voltage_limit, ux, uy);            // U_max − U_i (and + U_i: the same norm)
    if (limits.friction) {                        // μN_i ∓ F_i ≥ 0
      const double mu = *limits.friction;
      row(mu * N0(i), mu * nx - fx, mu * ny - fy);
      row(mu * N0(i), mu * nx + fx, mu * ny + fy);
    }
  }
  return best;
}

void checkAgainstBruteForce(const Vehicle& vehicle, const ProfileLimits& limits) {
  const StraightAcceleration a = maxStraightAcceleration(vehicle, limits);
  REQUIRE(a.status == ProfileStatus::kSolved);
  const double exact = exactMinimum(vehicle, limits);
  CHECK(a.max_acceleration == Approx(exact).epsilon(1e-9));
  // Along ψ* the brute force meets a*; along any ψ it admits at least a*.
  CHECK(bisectedAcceleration(vehicle, limits, a.worst_direction) ==
        Approx(a.max_acceleration).epsilon(1e-9));
  double lowest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 720; ++k) {
    const double brute = bisectedAcceleration(vehicle, limits, 2 * M_PI * k / 720);
    CHECK(a.max_acceleration <= brute * (1 + 1e-9));
    lowest = std::min(lowest, brute);
  }
  CHECK(a.max_acceleration >= lowest * (1 - 1e-4));  // 720 samples: within 1 − cos(π/720)
}

}  // namespace

TEST_CASE("straight acceleration: the paper vehicle, reactions and voltages", "[profile][sweep]") {
  const Vehicle& vehicle = test::paperVehicle();
  SECTION("24 V: the voltage binds") {
    checkAgainstBruteForce(vehicle, limitsWith(24, 0));
  }
  SECTION("400 V, eps = 2 N: a reaction binds") {
    const ProfileLimits limits = limitsWith(400, 2);
    checkAgainstBruteForce(vehicle, limits);
    CHECK(maxStraightAcceleration(vehicle, limits).binding_name.rfind("N", 0) == 0);
  }
}

TEST_CASE("straight acceleration: random vehicles with friction", "[profile][sweep]") {
  std::mt19937 rng(20240517);
  for (int k = 0; k < 6; ++k) {
    const Vehicle vehicle(test::randomVehicleParams(rng));
    const double margin = 0.05 * vehicle.staticMargin();
    const std::optional<double> mu = k % 2 ? std::optional<double>(0.6) : std::nullopt;
    INFO("vehicle " << k);
    checkAgainstBruteForce(vehicle, limitsWith(12.0 + 40.0 * k, margin, mu));
  }
}

TEST_CASE("straight acceleration: a vehicle that cannot stand has none", "[profile][sweep]") {
  const Vehicle& vehicle = test::paperVehicle();
  const StraightAcceleration a =
      maxStraightAcceleration(vehicle, limitsWith(24, vehicle.staticMargin() + 0.1));
  CHECK(a.status == ProfileStatus::kNoProfile);
  CHECK(a.message.find("cannot stand") != std::string::npos);
  CHECK_THROWS_AS(maxStraightAcceleration(vehicle, limitsWith(24, 0), {4}), InputError);
}
