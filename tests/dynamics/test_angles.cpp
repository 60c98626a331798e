// Heading arithmetic: wrapAngle against atan2(sin, cos), angularDistance against |wrapAngle(a −
// b)|.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "omniplan/dynamics/angles.hpp"

using namespace omniplan;

TEST_CASE("kPi is the double nearest pi", "[angles]") {
  REQUIRE(kPi == std::acos(-1.0));
  REQUIRE(std::sin(kPi) == Approx(0).margin(1e-15));
}

TEST_CASE("wrapAngle maps into -pi < x <= pi and moves by whole turns", "[angles]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-40, 40);
  for (int k = 0; k < 20000; ++k) {
    const double a = angle(rng);
    const double w = wrapAngle(a);
    REQUIRE(w > -kPi);
    REQUIRE(w <= kPi);
    // Same heading as a, computed another way.
    REQUIRE(std::abs(w - std::atan2(std::sin(a), std::cos(a))) < 1e-12);
    const double turns = (a - w) / (2 * kPi);
    REQUIRE(std::abs(turns - std::round(turns)) < 1e-12);
  }
  REQUIRE(wrapAngle(-kPi) == kPi);
  REQUIRE(wrapAngle(kPi) == kPi);
  REQUIRE(wrapAngle(3 * kPi) == Approx(kPi));
  REQUIRE(wrapAngle(0.25) == 0.25);
  REQUIRE(wrapAngle(2 * kPi + 0.25) == Approx(0.25));
}

TEST_CASE("angularDistance equals |wrapAngle(a - b)| bit for bit", "[angles]") {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> near(-kPi, kPi), far(-30, 30);
  for (int k = 0; k < 20000; ++k) {
    const double a = k % 2 ? near(rng) : far(rng), b = k % 3 ? near(rng) : far(rng);
    const double d = angularDistance(a, b);
    REQUIRE(d == std::abs(wrapAngle(a - b)));
    REQUIRE(d == angularDistance(b, a));
    REQUIRE(d >= 0);
    REQUIRE(d <= kPi);
  }
  REQUIRE(angularDistance(kPi - 0.05, -kPi + 0.05) == Approx(0.1));
  REQUIRE(angularDistance(0, kPi) == kPi);
}
