#pragma once
// The refinement's node count from its route (docs/planning.md §4, "Node count"): a long or twisty
// route gets proportionally more collocation intervals than a short one, and its coarse start, its
// screening solve and its per-solve time limit grow in proportion.
#include <vector>

#include <Eigen/Core>

namespace omniplan {

// What the node count looks at: the route the first guess retimes.
struct RouteShape {
  double length = 0;   // m
  double turning = 0;  // rad: the sum of |heading change| at the route's vertices
};

// Of a polyline (consecutive duplicate points are skipped).
RouteShape polylineShape(const std::vector<Eigen::Vector2d>& points);

// The intervals a route wants: length / spacing + per_radian × turning, as a multiple of the
// K = `reference_intervals` that suits a short route; never below 1, at most `max_scale`.
struct NodeCountRule {
  double spacing = 0.3;           // m of route per interval
  double per_radian = 6.0;        // intervals per radian of turning
  int reference_intervals = 100;  // the K that the fixed default was (RefinementOptions)
  double max_scale = 8;           // K at most 800
};

// 1 exactly when the route wants at most reference_intervals, so that short routes keep the K,
// coarse K and time limits they had.
double nodeScale(const RouteShape& shape, const NodeCountRule& rule = {});

// `intervals` (a K, a coarse K, a screening K) grown by `scale`: round(scale × intervals), the
// same number when scale is 1.
int scaledIntervals(int intervals, double scale);

}  // namespace omniplan
