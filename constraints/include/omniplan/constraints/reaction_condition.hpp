#pragma once
// Theorem 1 (exact no-overturn condition): N_i(v, U) − ε ≥ 0 for every wheel.
// In U-space an intersection of three half-spaces c_iᵀU ≥ ε − f_i(v) whose offsets move with v.
#include "omniplan/dynamics/model.hpp"

namespace omniplan {

class ReactionCondition {
 public:
  ReactionCondition(const Vehicle& vehicle, double margin) : vehicle_(&vehicle), margin_(margin) {}

  double margin() const { return margin_; }  // ε
  const Vehicle& vehicle() const { return *vehicle_; }

  // N_i − ε per wheel (≥ 0 where the condition holds).
  Vec3 value(const Vec3& v, const Vec3& U) const {
    return reactions(*vehicle_, v, U) - Vec3::Constant(margin_);
  }
  // min_i (N_i − ε): the worst wheel's margin.
  double minValue(const Vec3& v, const Vec3& U) const { return value(v, U).minCoeff(); }
  bool holds(const Vec3& v, const Vec3& U) const { return minValue(v, U) >= 0; }

  // Value with its gradients (rows per wheel) in v and U.
  Vec3 valueWithGradient(const Vec3& v, const Vec3& U, Mat3& d_dv, Mat3& d_dU) const {
    return reactionsWithJacobian(*vehicle_, v, U, d_dv, d_dU) - Vec3::Constant(margin_);
  }

  // Half-space form in U at fixed v: normals c_i (rows of C^N), offsets f_i^ε(v) = f_i(v) − ε;
  // the condition is C^N U + offsets ≥ 0.
  const Mat3& halfSpaceNormals() const { return vehicle_->CN(); }
  Vec3 halfSpaceOffsets(const Vec3& v) const {
    return reactionOffset(*vehicle_, v) - Vec3::Constant(margin_);
  }

 private:
  const Vehicle* vehicle_;
  double margin_;
};

}  // namespace omniplan
