#include "omniplan/constraints/concise_conditions.hpp"

#include <cmath>

#include "omniplan/dynamics/model.hpp"

namespace omniplan {

double theorem2Radius(const Vehicle& vehicle, const Vec3& v, double margin) {
  const Vec3 f = reactionOffset(vehicle, v) - Vec3::Constant(margin);
  return (f.array() / vehicle.CNRowNorms().array()).minCoeff();
}

Vec3 theorem3WheelMinima(const Vehicle& vehicle, double speed, double yaw_rate, double margin) {
  const Mat3& a = vehicle.AN();
  const Mat3& b = vehicle.BN();
  const double lambda = vehicle.lambda(), g = vehicle.params().gravity;
  const double w = yaw_rate;
  Vec3 V;
  for (int i = 0; i < 3; ++i)
    V(i) = -speed * std::hypot(a(i, 0) * w + b(i, 0), a(i, 1) * w + b(i, 1)) +
           (a(i, 2) * w + b(i, 2)) * lambda * w + vehicle.DN()(i) * g - margin;
  return V;
}

double theorem3Radius(const Vehicle& vehicle, double speed, double yaw_rate, double margin) {
  return (theorem3WheelMinima(vehicle, speed, yaw_rate, margin).array() /
          vehicle.CNRowNorms().array())
      .minCoeff();
}

}  // namespace omniplan
