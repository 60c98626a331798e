#pragma once
// The admissible voltages at one state: {U : N_i(v, U) − ε ≥ slack, μN_i ∓ F_i ≥ slack,
// |U_j| ≤ U_max} (docs/model.md §5, §4). N and F are affine in U at fixed v, so this is a
// polytope: at most 3 + 6 half-spaces G U ≥ h intersected with the voltage box. Built, tested and
// solved here once, for the start-state check (docs/model.md §11.3) and the kinodynamic planner's
// control sampling. Everything per state is fixed-size: nothing is allocated.
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "omniplan/constraints/no_slip_condition.hpp"
#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/constraints/voltage_box.hpp"

namespace omniplan {

struct VoltagePolytope {
  static constexpr int kMaxRows = 9;               // 3 reaction + 6 no-slip half-spaces
  static constexpr int kMaxPlanes = kMaxRows + 6;  // and the box's six faces
  Eigen::Matrix<double, kMaxRows, 3> normals;      // G (row r: ∂(value r)/∂U)
  Eigen::Matrix<double, kMaxRows, 1> offsets;      // h
  int rows = 0;
  double voltage_limit = 0;  // U_max

  // G_r U − h_r per half-space row (≥ 0 inside); entries past `rows` are unused.
  Eigen::Matrix<double, kMaxRows, 1> rowValues(const Vec3& U) const;
  // min_r (G_r U − h_r), the worst row's margin (+∞ without rows); the box is not included.
  double margin(const Vec3& U) const;
  // min of margin(U) and the box slack U_max − |U_j|: ≥ 0 inside.
  double slack(const Vec3& U) const;
  bool contains(const Vec3& U) const { return slack(U) >= 0; }

  // max over the box of margin(U): the best worst-row margin, ≥ 0 iff the polytope is not empty
  // (−∞ never: the box is bounded). The LP max s, s ≤ G_r U − h_r, |U_j| ≤ U_max, solved exactly
  // by enumerating its 4-D vertices (its feasible set holds no line, so a vertex is optimal).
  double bestWorstMargin() const;

  // Calls visit(U) at every vertex: each point where three of the planes (rows and box faces)
  // meet and that lies in the polytope up to 1e-9 U_max. A vertex where more than three planes
  // meet is visited once per triple. Returns the number of visits.
  template <class Visit>
  int forEachVertex(Visit&& visit) const;
  // The centroid of the vertices (inside by convexity; interior unless the polytope is flat);
  // false when there is none.
  bool vertexCentroid(Vec3& U) const;
};

// The polytope at pseudovelocity v: the reaction rows (Theorem 1) c_iᵀU + f_i^ε(v) ≥ slack, then,
// when `no_slip` is given, its six rows μN_i ∓ F_i ≥ slack (affine in U: value at U = 0 plus the
// U-gradient times U).
VoltagePolytope voltagePolytope(const ReactionCondition& reaction, const NoSlipCondition* no_slip,
                                const VoltageBox& box, const Vec3& v, double reaction_slack = 0,
                                double friction_slack = 0);

// max over |U_j| ≤ limit of min_i (c_iᵀU + offset_i) for up to VoltagePolytope::kMaxRows affine
// rows c_i (rows of `normals`): VoltagePolytope::bestWorstMargin with G = normals, h = −offsets.
// Throws std::invalid_argument for more rows.
double bestWorstMarginInVoltageBox(const Eigen::Matrix<double, Eigen::Dynamic, 3>& normals,
                                   const Eigen::VectorXd& offsets, double limit);

template <class Visit>
int VoltagePolytope::forEachVertex(Visit&& visit) const {
  // At most 15 planes n_kᵀU ≥ b_k: 455 triples, each a 3×3 solve.
  Eigen::Matrix<double, kMaxPlanes, 3> plane_normals;
  Eigen::Matrix<double, kMaxPlanes, 1> plane_offsets;
  int planes = 0;
  for (int r = 0; r < rows; ++r) {
    plane_normals.row(planes) = normals.row(r);
    plane_offsets(planes++) = offsets(r);
  }
  for (int i = 0; i < 3; ++i)
    for (double side : {1.0, -1.0}) {  // ±U_i ≥ −U_max
      plane_normals.row(planes) = side * Vec3::Unit(i).transpose();
      plane_offsets(planes++) = -voltage_limit;
    }
  const double tolerance = 1e-9 * std::max(1.0, voltage_limit);
  int visits = 0;
  for (int a = 0; a < planes; ++a)
    for (int b = a + 1; b < planes; ++b)
      for (int c = b + 1; c < planes; ++c) {
        Mat3 m;
        m << plane_normals.row(a), plane_normals.row(b), plane_normals.row(c);
        const double det = m.determinant();
        if (std::abs(det) < 1e-12 * m.rowwise().norm().prod()) continue;
        const Vec3 point = m.inverse() * Vec3(plane_offsets(a), plane_offsets(b), plane_offsets(c));
        if (slack(point) < -tolerance) continue;
        visit(point);
        ++visits;
      }
  return visits;
}

}  // namespace omniplan
