#pragma once
// A smooth signed distance field over the blocked cells of an occupancy grid, with a guaranteed
// lower bound: value(p) ≤ D(p), the exact signed distance from p to the union of the blocked
// cells' squares (negative inside the blocked union). Planning with value(p) ≥ footprint radius
// therefore keeps the true footprint clear, and the verification can use the same object.
//
// How (docs/distance_field.md):
//   1. D is exact at the lattice of cell corners ("nodes"): from a node, the nearest point of a
//      cell square whose corners are nodes is always one of its corners, so D(node) is an exact
//      Euclidean distance transform over nodes (two passes, linear time).
//   2. B(p) = the uniform bicubic B-spline with those node values as control points (no
//      prefilter): C2, nonnegative weights summing to 1 with mean position p.
//   3. D is 1-Lipschitz, hence |B(p) − D(p)| ≤ Σ w_k |n_k − p| ≤ sqrt(Σ w_k |n_k − p|²)
//      = h·sqrt(2/3) (h the resolution), plus a small allowance for double rounding; value()
//      returns S = B − errorBound().
//
// Cells outside the grid count as blocked (we cannot know what is there), so S < 0 on and
// outside the grid's rectangle.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace omniplan {

struct FieldValue {
  double value = 0;                                    // [m]
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();  // ∂value/∂(x, y) [m/m]
  Eigen::Matrix2d hessian = Eigen::Matrix2d::Zero();   // ∂²value/∂(x, y)² [1/m]
};

// The uniform cubic B-spline's weights at fraction u ∈ [0, 1] between nodes 0 and 1, for the
// nodes −1, 0, 1, 2 (value[k] = B(u − (k − 1))), with their first and second derivatives in u.
struct CubicBSplineWeights {
  double value[4];
  double first[4];
  double second[4];
};
CubicBSplineWeights cubicBSplineWeights(double u);

class DistanceField {
 public:
  // Nodes stored outside the grid on each side: the spline of value() reaches one cell beyond
  // the grid's rectangle and needs one node more.
  static constexpr int kMarginNodes = 2;

  // blocked: width*height bytes, row-major, row 0 the bottom row (y = origin.y); nonzero =
  // blocked. origin_m is the lower-left corner of cell (0, 0). Throws std::invalid_argument on
  // a non-positive size or resolution, a non-finite origin or a wrong blocked.size().
  DistanceField(int width, int height, double resolution_m, Eigen::Vector2d origin_m,
                const std::vector<std::uint8_t>& blocked);

  // S(p) ≤ D(p), with gradient and Hessian; allocation-free. Inside splineMin()..splineMax()
  // it is the spline B − errorBound() (C2). Beyond, it is S(q) − |p − q| with q the nearest
  // point of that rectangle (still ≤ D: D is 1-Lipschitz), continuous but with a kink at the
  // rectangle's edge. All-blocked grid: −∞ everywhere. A NaN coordinate gives a NaN value.
  FieldValue value(const Eigen::Vector2d& p_m) const;
  // b with |B(p) − D(p)| ≤ b inside the spline's rectangle [m].
  double errorBound() const { return error_bound_m_; }
  // Exact D at node (i, j), the corner at origin + resolution·(i, j); i ∈ [−kMarginNodes,
  // width + kMarginNodes], j likewise. −∞ when no cell is free. Throws std::out_of_range.
  double nodeDistance(int i, int j) const;

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_m_; }
  const Eigen::Vector2d& origin() const { return origin_m_; }
  // The rectangle of the spline: the grid's rectangle grown by one cell [m].
  Eigen::Vector2d splineMin() const;
  Eigen::Vector2d splineMax() const;

 private:
  // The spline at storage-lattice coordinates t (node index + kMarginNodes), t within
  // [1, nodes − 2] per axis.
  FieldValue splineValue(double tx, double ty) const;

  int width_, height_;
  double resolution_m_;
  Eigen::Vector2d origin_m_;
  int nodes_x_, nodes_y_;       // storage lattice, margins included
  std::vector<double> node_m_;  // D at the storage nodes, row-major, row 0 the bottom one
  double error_bound_m_ = 0;
  bool has_free_cell_ = false;
};

}  // namespace omniplan
