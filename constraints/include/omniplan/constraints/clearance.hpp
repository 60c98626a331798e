#pragma once
// Footprint clearance: the vehicle's footprint is the disk of footprint_radius around S.
// Clearance from an obstacle = signed distance from S to the obstacle − footprint radius
// (negative when they overlap), with its gradient in (x, y).
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "omniplan/constraints/distance_field.hpp"

namespace omniplan {

struct CircleObstacle {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0;
};
struct BoxObstacle {
  Eigen::Vector2d min = Eigen::Vector2d::Zero(), max = Eigen::Vector2d::Zero();
};
struct PolygonObstacle {
  std::vector<Eigen::Vector2d> vertices;  // convex, counterclockwise
};

struct ClearanceValue {
  double value = 0;                                    // signed distance − footprint radius
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();  // ∂value/∂(x, y)
};

// Signed distance from point p to each shape (negative inside), with gradient.
ClearanceValue signedDistance(const CircleObstacle& circle, const Eigen::Vector2d& p);
ClearanceValue signedDistance(const BoxObstacle& box, const Eigen::Vector2d& p);
ClearanceValue signedDistance(const PolygonObstacle& polygon, const Eigen::Vector2d& p);

// The footprint clearance condition for one obstacle set: value ≥ 0 when clear.
class ClearanceCondition {
 public:
  ClearanceCondition(double footprint_radius, std::vector<CircleObstacle> circles,
                     std::vector<BoxObstacle> boxes, std::vector<PolygonObstacle> polygons,
                     Eigen::Vector2d bounds_min, Eigen::Vector2d bounds_max,
                     std::shared_ptr<const DistanceField> grid = nullptr);
  double footprintRadius() const { return footprint_radius_; }
  // Minimum over all obstacles and the bounds' walls, with the gradient of the active one.
  ClearanceValue value(const Eigen::Vector2d& p) const;
  bool holds(const Eigen::Vector2d& p) const { return value(p).value >= 0; }
  // The two parts of value(): obstacles only, the occupancy grid's blocked cells included
  // (through the distance field's lower bound S ≤ D; +∞ when there are none), and the bounds' walls
  // only (distance inside the bounds rectangle, negative outside), each minus the footprint radius.
  ClearanceValue obstacleValue(const Eigen::Vector2d& p) const;
  ClearanceValue boundsValue(const Eigen::Vector2d& p) const;
  const Eigen::Vector2d& boundsMin() const { return bounds_min_; }
  const Eigen::Vector2d& boundsMax() const { return bounds_max_; }
  const std::vector<CircleObstacle>& circles() const { return circles_; }
  const std::vector<BoxObstacle>& boxes() const { return boxes_; }
  const std::vector<PolygonObstacle>& polygons() const { return polygons_; }
  const DistanceField* grid() const { return grid_.get(); }  // null: no occupancy grid

 private:
  double footprint_radius_;
  std::vector<CircleObstacle> circles_;
  std::vector<BoxObstacle> boxes_;
  std::vector<PolygonObstacle> polygons_;
  Eigen::Vector2d bounds_min_, bounds_max_;
  std::shared_ptr<const DistanceField> grid_;
};

}  // namespace omniplan
