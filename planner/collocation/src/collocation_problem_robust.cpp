// The robust rows' part of the Lagrangian Hessian (docs/robust.md §5), exact: every row is a
// function R(v, v̇) with v̇ = v̇(v, U), so with T = ∂(v, v̇)/∂(v, U) = [[I, 0], [∂v̇/∂v, C^v]]
//   ∇²_(v,U) Σ λ_r R_r = Tᵀ (Σ λ_r ∇²_(v,v̇) R_r) T + Σ_j (Σ λ_r ∂R_r/∂v̇_j) ∇²v̇_j,
// the last term in the v–v block only (v̇ is linear in U).
#include "collocation_problem_impl.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/model_hessians.hpp"

namespace omniplan {

const double* CollocationTranscription::Impl::addRobustHessian(int p, const CollocationPoint& z,
                                                               const double* l) const {
  const Vec3 v = z.segment<3>(kV), U = z.segment<3>(kU);
  Mat3 dvdot_dv, dvdot_dU;
  vdotJacobian(*vehicle, v, dvdot_dv, dvdot_dU);
  RobustHessian by_motion = RobustHessian::Zero();
  RobustGradient by_motion_gradient = RobustGradient::Zero();
  robust->addWeightedHessian(v, vdot(*vehicle, v, U), l, by_motion, by_motion_gradient);
  RobustHessian chain = RobustHessian::Zero();  // T
  chain.topLeftCorner<3, 3>().setIdentity();
  chain.bottomLeftCorner<3, 3>() = dvdot_dv;
  chain.bottomRightCorner<3, 3>() = dvdot_dU;
  RobustHessian by_variables = chain.transpose() * by_motion * chain;
  by_variables.topLeftCorner<3, 3>() +=
      vdotHessian(*vehicle, by_motion_gradient.tail<3>().transpose());
  H[p].block<6, 6>(kV, kV) += by_variables;
  return l + robust_rows;
}

}  // namespace omniplan
