// Theorems 2–4: the docs/model.md §9 radii, and the Theorem 3 / Theorem 4 wheel minima against brute-force
// minimisation of f_i over the speed circle / energy ellipsoid, plus the global-optimality
// certificate of Proposition 2 (A^df_i + μK ⪰ 0), on random vehicles (Mecanum and Δ ≠ 0
// included), the symmetric vehicle in both regimes and a near-hard case.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>

#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/dynamics/model.hpp"
#include "test_support/random_vehicle.hpp"

using namespace omniplan;

namespace {

// Golden-section refinement of a 1-D function on [lo, hi] (unimodal there).
template <class F>
double goldenMinimum(F&& f, double lo, double hi) {
  const double r = (std::sqrt(5.0) - 1) / 2;
  double a = lo, b = hi, x1 = b - r * (b - a), x2 = a + r * (b - a);
  double f1 = f(x1), f2 = f(x2);
  for (int k = 0; k < 200 && b - a > 1e-14; ++k) {
    if (f1 < f2) {
      b = x2, x2 = x1, f2 = f1, x1 = b - r * (b - a), f1 = f(x1);
    } else {
      a = x1, x1 = x2, f1 = f2, x2 = a + r * (b - a), f2 = f(x2);
    }
  }
  return std::min(f1, f2);
}

// min of f_i(v) − ε over v1² + v2² = v_S², v3 = Λω by sampling the angle and refining.
double bruteCircleMinimum(const Vehicle& vehicle, int wheel, double speed, double yaw_rate,
                          double margin) {
  auto f = [&](double angle) {
    const Vec3 v(speed * std::cos(angle), speed * std::sin(angle), vehicle.lambda() * yaw_rate);
    return reactionOffset(vehicle, v)(wheel) - margin;
  };
  const int samples = 720;
  int best = 0;
  double best_value = f(0);
  for (int k = 1; k < samples; ++k) {
    const double value = f(2 * M_PI * k / samples);
    if (value < best_value) best_value = value, best = k;
  }
  const double step = 2 * M_PI / samples;
  return std::min(best_value, goldenMinimum(f, (best - 1) * step, (best + 1) * step));
}

// min of q(d) over unit directions d: a Fibonacci lattice on the sphere, then pattern search from
// the best few lattice points in a chart around each.
template <class F>
double bruteSphereMinimum(F&& q) {
  const int samples = 6000;
  std::vector<std::pair<double, Vec3>> lattice;
  lattice.reserve(samples);
  const double golden_angle = M_PI * (3 - std::sqrt(5.0));
  for (int k = 0; k < samples; ++k) {
    const double z = 1 - 2 * (k + 0.5) / samples, r = std::sqrt(1 - z * z);
    const Vec3 d(r * std::cos(golden_angle * k), r * std::sin(golden_angle * k), z);
    lattice.emplace_back(q(d), d);
  }
  std::partial_sort(lattice.begin(), lattice.begin() + 6, lattice.end(),
                    [](const auto& a, const auto& b) { return a.first < b.first; });
  double best = lattice[0].first;
  for (int start = 0; start < 6; ++start) {
    Vec3 d = lattice[start].second;
    double value = lattice[start].first;
    for (double step = 0.05; step > 1e-11;) {
      Vec3 e1 = d.unitOrthogonal(), e2 = d.cross(e1);
      bool moved = false;
      for (const Vec3& move : {e1, Vec3(-e1), e2, Vec3(-e2)}) {
        const Vec3 trial = (d + step * move).normalized();
        const double trial_value = q(trial);
        // A real decrease: rounding noise along a flat great circle must not keep it walking.
        if (trial_value < value - 1e-15 * (1 + std::abs(value))) {
          value = trial_value, d = trial, moved = true;
          break;
        }
      }
      if (!moved) step *= 0.5;
    }
    best = std::min(best, value);
  }
  return best;
}

// min of f_i(v) − ε over ½vᵀKv = H, on the whitened sphere v = L⁻ᵀ w, ‖w‖ = √(2H).
double bruteEllipsoidMinimum(const Vehicle& vehicle, int wheel, double energy, double margin) {
  const double rho = std::sqrt(2 * energy);
  const Mat3 back = vehicle.kineticCholeskyL().transpose().inverse();  // v = L⁻ᵀ w
  return bruteSphereMinimum([&](const Vec3& direction) {
    return reactionOffset(vehicle, back * (rho * direction.normalized()))(wheel) - margin;
  });
}

double symmetricSwitch() {
  return symmetric::energySwitch(paperSymmetricParams());
}

// Proposition 2 with the global-optimality certificate: at the returned minimiser v* and
// multiplier μ = −dH_i/dH, (A^df_i + μK) v* = −b_i, ½v*ᵀKv* = H and A^df_i + μK ⪰ 0.
// Returns μ + λ_min(K^{-1/2} A^df_i K^{-1/2}) (0 in the hard case).
double checkCertificate(const Theorem4Bound& bound, int wheel, double energy) {
  const Vehicle& vehicle = bound.vehicle();
  Vec3 slope;
  const Vec3 minima = bound.wheelMinima(energy, 0.0, slope);
  const double mu = -slope(wheel);
  const Vec3 v = bound.minimizer(wheel, energy);
  const Mat3 H = reactionOffsetHessian(vehicle, wheel);
  const Vec3 b = vehicle.BN().row(wheel).transpose();
  const Mat3& K = vehicle.kinetic();
  const double scale = H.norm() * v.norm() + b.norm();
  CHECK(kineticEnergy(vehicle, v) == Approx(energy).epsilon(1e-12));
  CHECK(((H + mu * K) * v + b).norm() < 1e-8 * scale);
  CHECK(reactionOffset(vehicle, v)(wheel) == Approx(minima(wheel)).epsilon(1e-12));
  // Generalised eigenvalues of (A^df_i, K) = eigenvalues of L⁻¹ A^df_i L⁻ᵀ.
  const Mat3 L_inv = vehicle.kinetic().llt().matrixL().solve(Mat3(Mat3::Identity()));
  const double lowest =
      Eigen::SelfAdjointEigenSolver<Mat3>(L_inv * H * L_inv.transpose()).eigenvalues()(0);
  const double shift = mu + lowest;
  CHECK(shift >= -1e-9 * (std::abs(mu) + std::abs(lowest)));
  return shift;
}

}  // namespace

TEST_CASE("docs/model.md §9: r_2, r_3, r_4 at v = (0.3, -0.5, 0.2)",
          "[constraints][concise][reference]") {
  const Vehicle vehicle(paperSymmetricParams());
  const Vec3 v(0.3, -0.5, 0.2);
  const double energy = kineticEnergy(vehicle, v);
  CHECK(std::abs(energy - 0.5864) < 5e-5);
  CHECK(std::abs(theorem2Radius(vehicle, v, 0.0) - 47.71721) < 5e-6);
  CHECK(std::abs(theorem3Radius(vehicle, std::hypot(v(0), v(1)), v(2) / vehicle.lambda(), 0.0) -
                 47.62025) < 5e-6);
  const Theorem4Bound bound(vehicle);
  CHECK(std::abs(bound.radius(energy, 0.0) - 46.76189) < 5e-6);
  CHECK(std::abs(symmetric::theorem4WheelMinimum(vehicle.params(), energy, 0.0) /
                     symmetric::controlRowNorm(vehicle.params()) -
                 46.76189) < 5e-6);
}

TEST_CASE("Theorem 3 wheel minima equal brute-force minima over the speed circle",
          "[constraints][concise]") {
  std::mt19937 rng(31);
  for (int k = 0; k < 12; ++k) {
    const Vehicle vehicle =
        k == 0 ? Vehicle(paperSymmetricParams()) : test::randomVehicle(rng, test::cycleOptions(k));
    for (int s = 0; s < 8; ++s) {
      const double speed = test::uniform(rng, 0.0, 3.0), yaw_rate = test::uniform(rng, -8, 8);
      const double margin = test::uniform(rng, 0.0, 2.0);
      const Vec3 V = theorem3WheelMinima(vehicle, speed, yaw_rate, margin);
      for (int i = 0; i < 3; ++i) {
        INFO("vehicle " << k << " speed " << speed << " yaw rate " << yaw_rate << " wheel " << i);
        const double brute = bruteCircleMinimum(vehicle, i, speed, yaw_rate, margin);
        CHECK(std::abs(V(i) - brute) < 1e-9 * (1 + std::abs(brute)));
        const Vec3 v = theorem3Minimizer(vehicle, i, speed, yaw_rate);
        CHECK(std::hypot(v(0), v(1)) == Approx(speed).margin(1e-14));
        CHECK(reactionOffset(vehicle, v)(i) - margin == Approx(V(i)).epsilon(1e-12));
      }
      CHECK(theorem3Radius(vehicle, speed, yaw_rate, margin) ==
            Approx((V.array() / vehicle.CNRowNorms().array()).minCoeff()).epsilon(1e-14));
    }
  }
}

TEST_CASE("Theorem 4 wheel minima equal brute-force minima over the energy ellipsoid",
          "[constraints][concise][theorem4]") {
  std::mt19937 rng(41);
  int generic = 0, cases = 0;
  for (int k = 0; k < 10; ++k) {
    const Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(k));
    const Theorem4Bound bound(vehicle);
    for (int s = 0; s < 4; ++s) {
      // Energies from a walking pace to fast spinning.
      const double energy = kineticEnergy(vehicle, test::randomVelocity(rng, vehicle, 2.5, 8.0));
      const double margin = test::uniform(rng, 0.0, 1.0);
      const Vec3 H = bound.wheelMinima(energy, margin);
      for (int i = 0; i < 3; ++i) {
        INFO("vehicle " << k << " energy " << energy << " wheel " << i);
        const double brute = bruteEllipsoidMinimum(vehicle, i, energy, margin);
        CHECK(std::abs(H(i) - brute) < 1e-9 * (1 + std::abs(brute)));
        if (checkCertificate(bound, i, energy) > 1e-6) ++generic;
        ++cases;
      }
      CHECK(bound.radius(energy, margin) ==
            Approx((H.array() / vehicle.CNRowNorms().array()).minCoeff()).epsilon(1e-14));
    }
  }
  // Random vehicles are generic (gradient not orthogonal to the lowest eigenvector).
  CHECK(generic == cases);
}

TEST_CASE("Theorem 4 on the symmetric vehicle: both regimes of Corollary 4 and brute force",
          "[constraints][concise][theorem4]") {
  const VehicleParams p = paperSymmetricParams();
  const Vehicle vehicle(p);
  const Theorem4Bound bound(vehicle);
  const double h_star = symmetricSwitch();
  CHECK(h_star == Approx(0.0079375).epsilon(1e-12));
  for (double energy : {0.1 * h_star, 0.7 * h_star, h_star, 1.3 * h_star, 0.05, 0.5864, 3.0}) {
    const Vec3 H = bound.wheelMinima(energy, 0.0);
    for (int i = 0; i < 3; ++i) {
      INFO("energy " << energy << " (H* = " << h_star << ") wheel " << i);
      CHECK(H(i) == Approx(symmetric::theorem4WheelMinimum(p, energy, 0.0)).epsilon(1e-12));
      CHECK(std::abs(H(i) - bruteEllipsoidMinimum(vehicle, i, energy, 0.0)) < 1e-9);
      const double shift = checkCertificate(bound, i, energy);
      // Above H* the symmetric vehicle is in the hard case: μ = −λ_min.
      if (energy > 1.01 * h_star) CHECK(std::abs(shift) < 1e-9);
      if (energy < 0.99 * h_star) CHECK(shift > 1e-6);
    }
  }
}

TEST_CASE("Theorem 4 near the hard case (symmetric vehicle nudged) and at H = 0",
          "[constraints][concise][theorem4]") {
  for (double nudge : {1e-9, 1e-6, 1e-3}) {
    VehicleParams p = paperSymmetricParams();
    p.com_offset = nudge;
    p.wheels[1].axle_angle += nudge;
    const Vehicle vehicle(p);
    const Theorem4Bound bound(vehicle);
    for (double energy : {0.004, 0.0079, 0.02, 0.5864, 5.0}) {
      const Vec3 H = bound.wheelMinima(energy, 0.0);
      for (int i = 0; i < 3; ++i) {
        INFO("nudge " << nudge << " energy " << energy << " wheel " << i);
        CHECK(std::abs(H(i) - bruteEllipsoidMinimum(vehicle, i, energy, 0.0)) < 1e-9);
        checkCertificate(bound, i, energy);
      }
    }
  }
  const Vehicle vehicle(paperSymmetricParams());
  const Theorem4Bound bound(vehicle);
  CHECK((bound.wheelMinima(0.0, 0.5) - (vehicle.staticReactions() - Vec3::Constant(0.5))).norm() <
        1e-14);
  CHECK(bound.minimizer(1, 0.0).norm() == 0.0);
  CHECK(std::isnan(bound.radius(-1.0, 0.0)));
}

TEST_CASE("dH_i/dH = -μ matches finite differences", "[constraints][concise][theorem4]") {
  std::mt19937 rng(43);
  for (int k = 0; k < 6; ++k) {
    const Vehicle vehicle =
        k == 0 ? Vehicle(paperSymmetricParams()) : test::randomVehicle(rng, test::cycleOptions(k));
    const Theorem4Bound bound(vehicle);
    for (double energy : {0.003, 0.03, 0.3, 3.0}) {
      Vec3 slope;
      bound.wheelMinima(energy, 0.0, slope);
      const double h = 1e-6 * energy;
      const Vec3 fd =
          (bound.wheelMinima(energy + h, 0.0) - bound.wheelMinima(energy - h, 0.0)) / (2 * h);
      INFO("vehicle " << k << " energy " << energy);
      CHECK((slope - fd).norm() < 1e-5 * (1 + slope.norm()));
    }
  }
}

TEST_CASE("radii order: r_4 <= r_2 always, r_4 <= r_3 <= r_2 when K is diagonal",
          "[constraints][concise]") {
  std::mt19937 rng(47);
  for (int k = 0; k < 20; ++k) {
    const Vehicle vehicle = k % 2 == 0 ? Vehicle(paperSymmetricParams())
                                       : test::randomVehicle(rng, test::cycleOptions(k));
    const Theorem4Bound bound(vehicle);
    for (int s = 0; s < 20; ++s) {
      const Vec3 v = test::randomVelocity(rng, vehicle);
      const double margin = test::uniform(rng, 0.0, 1.0);
      const double r2 = theorem2Radius(vehicle, v, margin);
      const double r3 =
          theorem3Radius(vehicle, std::hypot(v(0), v(1)), v(2) / vehicle.lambda(), margin);
      const double r4 = bound.radius(kineticEnergy(vehicle, v), margin);
      const double tol = 1e-10 * (1 + std::abs(r2));
      CHECK(r3 <= r2 + tol);
      CHECK(r4 <= r2 + tol);
      if (k % 2 == 0) CHECK(r4 <= r3 + tol);
    }
  }
}

TEST_CASE("minimizeOnSphere: repeated, equal and zero eigenvalues, vanishing gradient parts",
          "[constraints][concise][theorem4]") {
  std::mt19937 rng(53);
  int hard = 0;
  for (int k = 0; k < 120; ++k) {
    // Eigenvalue patterns: distinct, repeated lowest, repeated highest, all equal, with zeros.
    const double a = test::uniform(rng, -3, 3), b = a + test::uniform(rng, 0.1, 3),
                 c = b + test::uniform(rng, 0.1, 3);
    const Vec3 patterns[] = {{a, b, c}, {a, a, c}, {a, b, b}, {a, a, a}, {0, 0, c}, {a, 0, 0}};
    Vec3 lambda = patterns[k % 6];
    if (!(lambda(0) <= lambda(1) && lambda(1) <= lambda(2)))
      std::sort(lambda.data(), lambda.data() + 3);
    Vec3 beta(test::uniform(rng, -2, 2), test::uniform(rng, -2, 2), test::uniform(rng, -2, 2));
    // Zero the gradient on some eigen-directions (the lowest ones make the hard case possible).
    const int zeros = (k / 6) % 4;
    if (zeros >= 1) beta(0) = 0;
    if (zeros >= 2 && lambda(1) == lambda(0)) beta(1) = 0;
    if (zeros == 3) beta(2) = 0;
    const double rho = std::pow(10.0, test::uniform(rng, -2, 1.5));
    const SphereMinimum m = minimizeOnSphere(lambda, beta, rho);
    auto q = [&](const Vec3& z) { return 0.5 * z.dot(lambda.asDiagonal() * z) + beta.dot(z); };
    INFO("lambda " << lambda.transpose() << " beta " << beta.transpose() << " rho " << rho);
    CHECK(m.z.norm() == Approx(rho).epsilon(1e-13));
    CHECK(m.value == Approx(q(m.z)).epsilon(1e-12).margin(1e-12));
    const double brute = bruteSphereMinimum([&](const Vec3& d) { return q(rho * d); });
    const double scale = 1 + std::abs(brute) + lambda.cwiseAbs().maxCoeff() * rho * rho;
    CHECK(std::abs(m.value - brute) < 1e-9 * scale);
    // Optimality certificate: (Λ + μI) z = −β with Λ + μI ⪰ 0.
    CHECK(((lambda + Vec3::Constant(m.multiplier)).asDiagonal() * m.z + beta).norm() <
          1e-9 * (1 + beta.norm() + lambda.cwiseAbs().maxCoeff() * rho));
    CHECK(m.multiplier + lambda(0) >= -1e-12 * (1 + std::abs(lambda(0))));
    if (std::abs(m.multiplier + lambda(0)) < 1e-12) ++hard;
  }
  CHECK(hard > 12);  // the hard case was exercised
  const SphereMinimum zero = minimizeOnSphere(Vec3(1, 2, 3), Vec3(1, 1, 1), 0.0);
  CHECK(zero.z.norm() == 0.0);
  CHECK(zero.value == 0.0);
}
