// The robust rows' part of the Lagrangian Hessian (docs/robust.md §5): an approximation. A
// robust reaction row is the reaction of a vehicle near the nominal one, so it gets the nominal
// N_i's curvature; a robust voltage row that of the nominal U_i(v, v̇(v, U)) = U_i, which is
// zero. The rows and their Jacobian are exact, so the solution is; only Newton's steps differ.
#include "collocation_problem_impl.hpp"
#include "omniplan/dynamics/model.hpp"

namespace omniplan {

const double* CollocationTranscription::Impl::addRobustHessian(int p, const double* l) const {
  Mat3 Hv = Mat3::Zero();
  for (int r = 0; r < robust->reactionRows(); ++r)
    Hv += l[r] * reactionOffsetHessian(*vehicle, robust->wheelOfRow(r));
  H[p].block<3, 3>(kV, kV) += Hv;
  return l + robust_rows;
}

}  // namespace omniplan
