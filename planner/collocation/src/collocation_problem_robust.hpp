#pragma once
// The robust rows of a collocation point (docs/robust.md §2–§5): every vehicle of the map's
// uncertainty box, following the point's motion (v, v̇(v, U)), keeps N_i ≥ ε and
// |U_i| ≤ U_max − U_reserve. Included by collocation_problem_rows.cpp (the row traversal) and
// collocation_problem_hessian.cpp (the Hessian's pattern).
#include "collocation_problem_impl.hpp"
#include "omniplan/dynamics/model.hpp"

namespace omniplan {

// Rows of RobustConditions at (v, v̇ = vdot(v, U)); the gradient in (v, v̇) is carried to (v, U)
// through ∂v̇/∂v and ∂v̇/∂U = C^v.
template <class Sink>
void CollocationTranscription::Impl::robustRows(const CollocationPoint& z, int p, int& row,
                                                Sink& out) const {
  const Vec3 v = z.segment<3>(kV), U = z.segment<3>(kU);
  Mat3 dvdot_dv, dvdot_dU;
  vdotJacobian(*vehicle, v, dvdot_dv, dvdot_dU);
  RobustRows values;
  robust->evaluate(v, vdot(*vehicle, v, U), values);
  const int base = pointIndex(p);
  for (int r = 0; r < values.count; ++r, ++row) {
    const RobustGradient& g = values.gradient[r];
    const Eigen::RowVector3d by_vdot = g.tail<3>();
    const Eigen::RowVector3d dv = g.head<3>() + by_vdot * dvdot_dv;
    const Eigen::RowVector3d dU = by_vdot * dvdot_dU;
    for (int l = 0; l < 3; ++l) out.add(row, base + kV + l, dv(l));
    for (int l = 0; l < 3; ++l) addPointColumn(out, row, p, kU + l, dU(l));
    out.value(row, values.value[r]);
  }
}

// The Hessian entries the robust rows add to the nominal pattern (lower triangle): at a knot its
// U–v block and the U–U entries off the diagonal; at a midpoint, whose voltage is the knots'
// mean, its U–v block against both knots' voltages and its U–U block's off-diagonal entries in
// the knots' cross block (the diagonals are in the nominal pattern).
template <class Sink>
void CollocationTranscription::Impl::robustHessianEntries(Sink& out) const {
  for (int p = 0; p < P; ++p) {
    const Mat9& h = H[p];
    if (p % 2 == 0) {
      const int base = pointIndex(p);
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) out.add(base + kU + a, base + kV + b, h(kU + a, kV + b));
        for (int b = 0; b < a; ++b) {
          double value = h(kU + a, kU + b);
          if (p > 0) value += 0.25 * H[p - 1](kU + a, kU + b);
          if (p + 1 < P) value += 0.25 * H[p + 1](kU + a, kU + b);
          out.add(base + kU + a, base + kU + b, value);
        }
      }
    } else {
      const int mid = pointIndex(p), before = pointIndex(p - 1), after = pointIndex(p + 1);
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
          const double half = 0.5 * h(kU + a, kV + b);
          out.add(mid + kV + b, before + kU + a, half);
          out.add(after + kU + a, mid + kV + b, half);
          if (a != b) out.add(after + kU + a, before + kU + b, 0.25 * h(kU + a, kU + b));
        }
      }
    }
  }
}

}  // namespace omniplan
