#pragma once
// Voltage bounds |U_i| ≤ U_max.
#include <cmath>

#include "omniplan/dynamics/types.hpp"

namespace omniplan {

class VoltageBox {
 public:
  explicit VoltageBox(double limit) : limit_(limit) {}
  double limit() const { return limit_; }  // U_max

  // U_max − |U_i| per motor (≥ 0 where the bound holds).
  Vec3 value(const Vec3& U) const { return Vec3::Constant(limit_) - U.cwiseAbs(); }
  double minValue(const Vec3& U) const { return value(U).minCoeff(); }
  bool holds(const Vec3& U) const { return minValue(U) >= 0; }
  // ∂/∂U of value: diag(−sign U_i) (a subgradient at U_i = 0).
  Mat3 gradient(const Vec3& U) const {
    return Vec3(-sign(U(0)), -sign(U(1)), -sign(U(2))).asDiagonal();
  }
  Vec3 clamp(const Vec3& U) const { return U.cwiseMax(-limit_).cwiseMin(limit_); }

 private:
  static double sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }
  double limit_;
};

}  // namespace omniplan
