#pragma once
// π and heading arithmetic on the circle, shared by every stage.
#include <cmath>

namespace omniplan {

inline constexpr double kPi = 3.14159265358979323846;  // the double nearest π (= M_PI)

// a wrapped to (−π, π]. std::remainder is exact, so a wrapped angle differs from a by an exact
// multiple of the double 2π; −π maps to +π so that every heading has one representative.
inline double wrapAngle(double a) {
  a = std::remainder(a, 2 * kPi);
  return a <= -kPi ? a + 2 * kPi : a;
}

// The smallest angle between headings a and b, in [0, π]: |wrapAngle(a − b)|, bit for bit, with
// a branch instead of std::remainder for the usual |a − b| ≤ 2π (nearest-neighbour hot path).
inline double angularDistance(double a, double b) {
  double d = std::abs(a - b);
  if (d > 2 * kPi) d = std::abs(std::remainder(d, 2 * kPi));
  if (d > kPi) d = 2 * kPi - d;  // exact: Sterbenz, π < d ≤ 2π
  return d;
}

}  // namespace omniplan
