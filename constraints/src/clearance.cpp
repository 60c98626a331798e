#include "omniplan/constraints/clearance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace omniplan {

using Eigen::Vector2d;

namespace {

// Unit vector along d, or `fallback` when d is (numerically) zero: the distance is not
// differentiable there, any unit vector is a valid subgradient direction.
Vector2d unitOr(const Vector2d& d, const Vector2d& fallback) {
  const double n = d.norm();
  return n > 1e-300 ? Vector2d(d / n) : fallback;
}

void keepSmaller(ClearanceValue& best, const ClearanceValue& candidate) {
  if (candidate.value < best.value) best = candidate;
}

}  // namespace

ClearanceValue signedDistance(const CircleObstacle& circle, const Vector2d& p) {
  const Vector2d d = p - circle.center;
  ClearanceValue out;
  out.value = d.norm() - circle.radius;
  out.gradient = unitOr(d, Vector2d::UnitX());
  return out;
}

ClearanceValue signedDistance(const BoxObstacle& box, const Vector2d& p) {
  const Vector2d center = 0.5 * (box.min + box.max);
  const Vector2d half = 0.5 * (box.max - box.min);
  const Vector2d offset = p - center;
  // q_k > 0: outside the slab of axis k, by q_k.
  const Vector2d q = offset.cwiseAbs() - half;
  const Vector2d sign(offset(0) >= 0 ? 1.0 : -1.0, offset(1) >= 0 ? 1.0 : -1.0);
  ClearanceValue out;
  if (q(0) > 0 || q(1) > 0) {
    const Vector2d outside = q.cwiseMax(0.0);
    out.value = outside.norm();
    out.gradient = outside.cwiseProduct(sign) / out.value;
  } else {
    // Inside: the nearest face is the one of the larger (less negative) q.
    const int axis = q(0) >= q(1) ? 0 : 1;
    out.value = q(axis);
    out.gradient = Vector2d::Zero();
    out.gradient(axis) = sign(axis);
  }
  return out;
}

ClearanceValue signedDistance(const PolygonObstacle& polygon, const Vector2d& p) {
  const std::size_t n = polygon.vertices.size();
  // For a convex counterclockwise polygon the outward normal of edge (a, b) is (dy, −dx)/|d|.
  // Inside, the signed distance is max over edges of the distance to the edge's line (≤ 0);
  // outside, it is the distance to the nearest point of the boundary (the nearest segment).
  double max_line = -std::numeric_limits<double>::infinity();
  Vector2d max_line_normal = Vector2d::UnitX();
  double best_sq = std::numeric_limits<double>::infinity();
  Vector2d best_delta = Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Vector2d& a = polygon.vertices[i];
    const Vector2d& b = polygon.vertices[(i + 1) % n];
    const Vector2d edge = b - a;
    const double length_sq = edge.squaredNorm();
    const Vector2d normal = Vector2d(edge(1), -edge(0)) / std::sqrt(length_sq);
    const double line = normal.dot(p - a);
    if (line > max_line) {
      max_line = line;
      max_line_normal = normal;
    }
    const double s = std::clamp((p - a).dot(edge) / length_sq, 0.0, 1.0);
    const Vector2d delta = p - (a + s * edge);
    const double sq = delta.squaredNorm();
    if (sq < best_sq) {
      best_sq = sq;
      best_delta = delta;
    }
  }
  ClearanceValue out;
  if (max_line <= 0) {
    out.value = max_line;
    out.gradient = max_line_normal;
  } else {
    out.value = std::sqrt(best_sq);
    out.gradient = unitOr(best_delta, max_line_normal);
  }
  return out;
}

ClearanceCondition::ClearanceCondition(double footprint_radius, std::vector<CircleObstacle> circles,
                                       std::vector<BoxObstacle> boxes,
                                       std::vector<PolygonObstacle> polygons,
                                       Eigen::Vector2d bounds_min, Eigen::Vector2d bounds_max,
                                       std::shared_ptr<const DistanceField> grid)
    : footprint_radius_(footprint_radius),
      circles_(std::move(circles)),
      boxes_(std::move(boxes)),
      polygons_(std::move(polygons)),
      bounds_min_(std::move(bounds_min)),
      bounds_max_(std::move(bounds_max)),
      grid_(std::move(grid)) {}

ClearanceValue ClearanceCondition::obstacleValue(const Vector2d& p) const {
  ClearanceValue best;
  best.value = std::numeric_limits<double>::infinity();
  for (const CircleObstacle& c : circles_) keepSmaller(best, signedDistance(c, p));
  for (const BoxObstacle& b : boxes_) keepSmaller(best, signedDistance(b, p));
  for (const PolygonObstacle& g : polygons_) keepSmaller(best, signedDistance(g, p));
  if (grid_) {
    const FieldValue f = grid_->value(p);
    keepSmaller(best, ClearanceValue{f.value, f.gradient});
  }
  best.value -= footprint_radius_;
  return best;
}

ClearanceValue ClearanceCondition::boundsValue(const Vector2d& p) const {
  // Distance to each wall, measured into the free side; the smallest one is active.
  const double walls[4] = {p(0) - bounds_min_(0), bounds_max_(0) - p(0), p(1) - bounds_min_(1),
                           bounds_max_(1) - p(1)};
  const Vector2d normals[4] = {Vector2d::UnitX(), -Vector2d::UnitX(), Vector2d::UnitY(),
                               -Vector2d::UnitY()};
  int active = 0;
  for (int k = 1; k < 4; ++k)
    if (walls[k] < walls[active]) active = k;
  ClearanceValue out;
  out.value = walls[active] - footprint_radius_;
  out.gradient = normals[active];
  return out;
}

ClearanceValue ClearanceCondition::value(const Vector2d& p) const {
  ClearanceValue best = boundsValue(p);
  keepSmaller(best, obstacleValue(p));
  return best;
}

}  // namespace omniplan
