#pragma once
// Keep-in regions (docs/formats.md §2): convex polygons the footprint (the disk of
// footprint_radius around S) must stay inside, each of them. Per edge the row
// n·(S − a) − footprint_radius ≥ 0 (n the inward unit normal, a a vertex of the edge) is linear in
// S; the condition's value is the smallest row. Allocation-free after construction.
#include <vector>

#include "omniplan/constraints/clearance.hpp"

namespace omniplan {

class KeepInCondition {
 public:
  KeepInCondition() = default;
  // `polygons` convex and counterclockwise (as the map loader checks).
  KeepInCondition(double footprint_radius, const std::vector<PolygonObstacle>& polygons);
  bool empty() const { return normals_.empty(); }
  // One row per polygon edge, in polygon order.
  int rowCount() const { return static_cast<int>(normals_.size()); }
  // Row k: value and (constant) gradient in (x, y).
  ClearanceValue row(int k, const Eigen::Vector2d& p) const;
  // The smallest row (+∞ when there is no polygon).
  ClearanceValue value(const Eigen::Vector2d& p) const;
  bool holds(const Eigen::Vector2d& p) const { return value(p).value >= 0; }

 private:
  std::vector<Eigen::Vector2d> normals_, points_;
  double footprint_radius_ = 0;
};

}  // namespace omniplan
