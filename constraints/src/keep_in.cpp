#include "omniplan/constraints/keep_in.hpp"

#include <limits>

namespace omniplan {

KeepInCondition::KeepInCondition(double footprint_radius,
                                 const std::vector<PolygonObstacle>& polygons)
    : footprint_radius_(footprint_radius) {
  for (const PolygonObstacle& polygon : polygons) {
    const std::size_t n = polygon.vertices.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d& a = polygon.vertices[k];
      const Eigen::Vector2d d = polygon.vertices[(k + 1) % n] - a;
      // Counterclockwise: the interior is to the left of each edge, normal (−dy, dx).
      normals_.push_back(Eigen::Vector2d(-d(1), d(0)).normalized());
      points_.push_back(a);
    }
  }
}

ClearanceValue KeepInCondition::row(int k, const Eigen::Vector2d& p) const {
  return {normals_[k].dot(p - points_[k]) - footprint_radius_, normals_[k]};
}

ClearanceValue KeepInCondition::value(const Eigen::Vector2d& p) const {
  ClearanceValue best{std::numeric_limits<double>::infinity(), Eigen::Vector2d::Zero()};
  for (int k = 0; k < rowCount(); ++k) {
    const ClearanceValue r = row(k, p);
    if (r.value < best.value) best = r;
  }
  return best;
}

}  // namespace omniplan
