// Spec §9 test vector: numbers from an independent Newton–Euler implementation.
#include <catch2/catch.hpp>

#include "omniplan/dynamics/model.hpp"

using namespace omniplan;

namespace {
void requireRelative(const Vec3& got, const Vec3& want, double tol) {
  for (int i = 0; i < 3; ++i) {
    INFO("component " << i << ": got " << got(i) << ", want " << want(i));
    REQUIRE(std::abs(got(i) - want(i)) <= tol * std::abs(want(i)));
  }
}
}  // namespace

TEST_CASE("spec test vector: vdot, N and f on the paper vehicle", "[dynamics][reference]") {
  const Vehicle vehicle(paperSymmetricParams());
  const Vec3 v(0.3, -0.5, 0.2), U(10, -5, 3);
  requireRelative(vdot(vehicle, v, U), Vec3(0.2767755192, 0.1461973010, 0.8238682120), 1e-9);
  requireRelative(reactions(vehicle, v, U), Vec3(8.6627373542, 8.6769637472, 12.0902988986), 1e-9);
  requireRelative(reactionOffset(vehicle, v), Vec3(9.8104397075, 9.6812033064, 9.9383569861), 1e-9);
}

TEST_CASE("inverse dynamics inverts forward dynamics", "[dynamics]") {
  const Vehicle vehicle(paperSymmetricParams());
  const Vec3 v(0.3, -0.5, 0.2), U(10, -5, 3);
  const Vec3 back = inverseDynamics(vehicle, v, vdot(vehicle, v, U));
  REQUIRE((back - U).norm() < 1e-10);
}
