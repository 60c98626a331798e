#pragma once
// Statement 3: at rest N_i = d_i g; all > ε iff S projects far enough inside the contact triangle.
#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

class StaticCondition {
 public:
  StaticCondition(const Vehicle& vehicle, double margin);
  const Vec3& reactions() const { return reactions_; }  // D^N g
  Vec3 value() const { return reactions_ - Vec3::Constant(margin_); }
  double minValue() const { return value().minCoeff(); }  // static margin
  bool holds() const { return minValue() > 0; }

 private:
  Vec3 reactions_;
  double margin_;
};

}  // namespace omniplan
