#pragma once
// The robust rows of a collocation point (docs/robust.md §2–§5): every vehicle of the map's
// uncertainty box, following the point's motion (v, v̇(v, U)), keeps N_i ≥ ε and
// |U_i| ≤ U_max − U_reserve. Included by collocation_problem_rows.cpp (the row traversal).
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

}  // namespace omniplan
