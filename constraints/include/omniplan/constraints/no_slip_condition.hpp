#pragma once
// Coulomb no-slip at the rollers: |F_i| ≤ μ N_i, written smoothly as the two inequalities
// μ N_i − F_i ≥ 0 and μ N_i + F_i ≥ 0 (docs/model.md §4).
#include "omniplan/dynamics/model.hpp"

namespace omniplan {

class NoSlipCondition {
 public:
  NoSlipCondition(const Vehicle& vehicle, double friction) : vehicle_(&vehicle), mu_(friction) {}
  double friction() const { return mu_; }  // μ

  // μ N_i − |F_i| per wheel (≥ 0 where the wheel does not slip).
  Vec3 value(const Vec3& v, const Vec3& U) const {
    return mu_ * reactions(*vehicle_, v, U) - traction(*vehicle_, v, U).cwiseAbs();
  }
  double minValue(const Vec3& v, const Vec3& U) const { return value(v, U).minCoeff(); }
  bool holds(const Vec3& v, const Vec3& U) const { return minValue(v, U) >= 0; }

  // The six smooth inequalities: rows 0..2 are μN − F, rows 3..5 are μN + F.
  Eigen::Matrix<double, 6, 1> smoothValue(const Vec3& v, const Vec3& U) const {
    const Vec3 N = reactions(*vehicle_, v, U), F = traction(*vehicle_, v, U);
    Eigen::Matrix<double, 6, 1> g;
    g << mu_ * N - F, mu_ * N + F;
    return g;
  }
  // The same with gradients.
  Eigen::Matrix<double, 6, 1> smoothValueWithGradient(const Vec3& v, const Vec3& U,
                                                      Eigen::Matrix<double, 6, 3>& d_dv,
                                                      Eigen::Matrix<double, 6, 3>& d_dU) const {
    Mat3 dN_dv, dN_dU, dF_dv, dF_dU;
    const Vec3 N = reactionsWithJacobian(*vehicle_, v, U, dN_dv, dN_dU);
    const Vec3 F = tractionWithJacobian(*vehicle_, v, U, dF_dv, dF_dU);
    Eigen::Matrix<double, 6, 1> g;
    g << mu_ * N - F, mu_ * N + F;
    d_dv << mu_ * dN_dv - dF_dv, mu_ * dN_dv + dF_dv;
    d_dU << mu_ * dN_dU - dF_dU, mu_ * dN_dU + dF_dU;
    return g;
  }

 private:
  const Vehicle* vehicle_;
  double mu_;
};

}  // namespace omniplan
