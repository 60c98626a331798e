// The 2-D centre-of-mass offset QS = Δ_ξ e_ξ + Δ_η e_η (docs/model.md §10): reference values of
// an independent implementation, invariance under a rotation of the platform frame (which turns
// a vehicle with Δ_ξ = 0 into one with Δ_ξ ≠ 0), and the momentum theorems.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "omniplan/dynamics/model.hpp"
#include "test_support/momentum_balance.hpp"
#include "test_support/random_vehicle.hpp"

using namespace omniplan;

namespace {

void requireClose(const Vec3& got, const Vec3& want, double tol) {
  INFO("got " << got.transpose() << ", want " << want.transpose());
  REQUIRE((got - want).lpNorm<Eigen::Infinity>() <= tol * std::max(1.0, want.norm()));
}

// The same vehicle described in a platform frame turned by ψ about the vertical:
// α_i, β_i → α_i − ψ, and (Δ_ξ, Δ_η) rotated by −ψ.
VehicleParams rotatedFrame(VehicleParams p, double psi) {
  for (WheelParams& w : p.wheels) {
    w.position_angle -= psi;
    w.axle_angle -= psi;
  }
  const double c = std::cos(psi), s = std::sin(psi);
  const double xi = p.com_offset_xi, eta = p.com_offset;
  p.com_offset_xi = c * xi + s * eta;
  p.com_offset = -s * xi + c * eta;
  return p;
}

Vec3 rotatedPlanar(const Vec3& v, double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  return {c * v(0) + s * v(1), -s * v(0) + c * v(1), v(2)};
}

}  // namespace

TEST_CASE("2-D centre-of-mass offset: docs/model.md §10 reference values", "[dynamics][com2d]") {
  VehicleParams p = paperSymmetricParams();
  p.com_offset_xi = 0.007;
  p.com_offset = -0.004;
  const Vehicle vehicle(p);
  requireClose(vehicle.sigma().row(0).transpose(), Vec3(10.0, 17.320508076, 12.695304758), 1e-9);
  requireClose(vehicle.sigma().row(1).transpose(), Vec3(-20.0, 0.0, 13.774178741), 1e-9);
  requireClose(vehicle.sigma().row(2).transpose(), Vec3(10.0, -17.320508076, 13.779740095), 1e-9);
  const Vec3 v(0.3, -0.5, 0.2), U(10, -5, 3);
  requireClose(vdot(vehicle, v, U), Vec3(0.2781779496, 0.1486515542, 0.7623806651), 1e-9);
  requireClose(reactions(vehicle, v, U), Vec3(9.7168664739, 8.1488598745, 11.5642736516), 1e-9);
  requireClose(vehicle.staticReactions(), Vec3(10.8645328597, 9.2868000000, 9.2786671403), 1e-9);
  // The contact points as §10 defines them.
  for (int i = 0; i < 3; ++i) {
    const WheelParams& w = p.wheels[i];
    REQUIRE(vehicle.contactXi()(i) ==
            Approx(w.distance * std::cos(w.position_angle) - 0.007).margin(1e-15));
    REQUIRE(vehicle.contactEta()(i) ==
            Approx(w.distance * std::sin(w.position_angle) + 0.004).margin(1e-15));
  }
}

TEST_CASE("2-D offset: turning the platform frame changes neither N nor the motion",
          "[dynamics][com2d]") {
  std::mt19937 rng(14);
  for (int trial = 0; trial < 30; ++trial) {
    VehicleParams p = test::randomVehicleParams(rng);
    // Half the trials start on the η axis (Δ_ξ = 0, the §2 form of σ_i3), half off it.
    if (trial % 2) p.com_offset_xi = test::uniform(rng, -0.03, 0.03);
    const double psi = test::uniform(rng, -3, 3);
    const Vehicle vehicle(p), turned(rotatedFrame(p, psi));
    INFO("trial " << trial << ", psi " << psi);
    REQUIRE(turned.params().com_offset_xi != 0);
    const Vec3 v(test::uniform(rng, -1, 1), test::uniform(rng, -1, 1), test::uniform(rng, -1, 1));
    const Vec3 U(test::uniform(rng, -20, 20), test::uniform(rng, -20, 20),
                 test::uniform(rng, -20, 20));
    const Vec3 turned_v = rotatedPlanar(v, psi);
    requireClose(reactions(turned, turned_v, U), reactions(vehicle, v, U), 1e-11);
    requireClose(vdot(turned, turned_v, U), rotatedPlanar(vdot(vehicle, v, U), psi), 1e-11);
    requireClose(turned.sigma() * turned_v, vehicle.sigma() * v, 1e-11);  // wheel rates
  }
}

TEST_CASE("2-D offset: momentum theorems hold at the offset centre of mass", "[dynamics][com2d]") {
  std::mt19937 rng(41);
  for (int trial = 0; trial < 30; ++trial) {
    VehicleParams p = test::randomVehicleParams(rng);
    p.com_offset_xi = test::uniform(rng, -0.03, 0.03);
    const Vehicle vehicle(p);
    const Vec3 v(test::uniform(rng, -1, 1), test::uniform(rng, -1, 1), test::uniform(rng, -1, 1));
    const Vec3 U(test::uniform(rng, -20, 20), test::uniform(rng, -20, 20),
                 test::uniform(rng, -20, 20));
    INFO("trial " << trial);
    const Vec3 N = reactions(vehicle, v, U);
    REQUIRE(N.sum() == Approx(p.mass * p.gravity).epsilon(1e-12));  // vertical momentum
    // A N = r from the geometry, with a_i, b_i written out here from δ_i, α_i and the offsets.
    Mat3 A;
    for (int i = 0; i < 3; ++i) {
      const WheelParams& w = p.wheels[i];
      A.col(i) = Vec3(1, w.distance * std::sin(w.position_angle) - p.com_offset,
                      -(w.distance * std::cos(w.position_angle) - p.com_offset_xi));
    }
    requireClose(A * N, A * test::reactionsFromMomentumTheorems(vehicle, v, U), 1e-10);
    // Σ F_i r_i = m a_S and the yaw moment about the offset S.
    requireClose(test::horizontalResultant(vehicle, traction(vehicle, v, U)),
                 test::requiredHorizontalResultant(vehicle, v, U), 1e-10);
    // Inverse dynamics still inverts forward dynamics.
    requireClose(inverseDynamics(vehicle, v, vdot(vehicle, v, U)), U, 1e-10);
  }
}

TEST_CASE("2-D offset: at Δ_ξ → 0 the general σ_i3 meets today's form", "[dynamics][com2d]") {
  std::mt19937 rng(7);
  const VehicleParams p = test::randomVehicleParams(rng);  // Δ_ξ = 0: the §2 form of σ_i3
  const Vehicle a(p);
  // A tiny Δ_ξ takes the general branch (a_i sin φ_i − b_i cos φ_i) and lands next to it.
  VehicleParams tiny = p;
  tiny.com_offset_xi = 1e-12;
  const Vehicle c(tiny);
  REQUIRE((c.sigma() - a.sigma()).lpNorm<Eigen::Infinity>() < 1e-9);
  REQUIRE((c.AN() - a.AN()).lpNorm<Eigen::Infinity>() < 1e-9 * a.AN().norm());
  // The §9 reference vector on the paper vehicle (Δ_ξ = 0) is unchanged.
  const Vehicle paper(paperSymmetricParams());
  requireClose(reactions(paper, Vec3(0.3, -0.5, 0.2), Vec3(10, -5, 3)),
               Vec3(8.6627373542, 8.6769637472, 12.0902988986), 1e-9);
}
