// The node count of the refinement from the route's length and turning (node_count.hpp).
#include "omniplan/collocation/node_count.hpp"

#include <algorithm>
#include <cmath>

namespace omniplan {

RouteShape polylineShape(const std::vector<Eigen::Vector2d>& points) {
  RouteShape shape;
  Eigen::Vector2d last_direction = Eigen::Vector2d::Zero();
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Eigen::Vector2d step = points[i] - points[i - 1];
    const double length = step.norm();
    if (!(length > 1e-12)) continue;
    shape.length += length;
    const Eigen::Vector2d direction = step / length;
    if (last_direction.squaredNorm() > 0)
      shape.turning += std::atan2(
          std::abs(last_direction.x() * direction.y() - last_direction.y() * direction.x()),
          last_direction.dot(direction));
    last_direction = direction;
  }
  return shape;
}

double nodeScale(const RouteShape& shape, const NodeCountRule& rule) {
  const double wanted = shape.length / rule.spacing + rule.per_radian * shape.turning;
  return std::clamp(wanted / rule.reference_intervals, 1.0, std::max(1.0, rule.max_scale));
}

int scaledIntervals(int intervals, double scale) {
  return scale == 1.0 ? intervals : static_cast<int>(std::lround(scale * intervals));
}

}  // namespace omniplan
