// The Lagrangian Hessian of the transcription, σ ∇²f + Σ λ_j ∇²g_j, per point in 9×9 blocks
// (the model's second derivatives from dynamics/model_hessians.hpp), folded onto the variables:
// a midpoint's voltage is the mean of its knots'.
#include <algorithm>
#include <cmath>

#include "collocation_problem_impl.hpp"
#include "collocation_problem_robust.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/model_hessians.hpp"

namespace omniplan {

namespace {

// Adds Σ_c w_c ∇²F_c(z) to H (full symmetric 9×9).
void addDynamicsHessian(const Vehicle& vehicle, const CollocationPoint& z, const Vec6& w, Mat9& H) {
  H.block<4, 4>(kTheta, kTheta) += poseRateHessian(z(kTheta), z.segment<3>(kV), w.head<3>());
  H.block<3, 3>(kV, kV) += vdotHessian(vehicle, w.tail<3>());
}

// Lower-triangular (row ≥ col) entries of one point's 9×9 block that can be nonzero.
constexpr int kPointHessianPattern[][2] = {
    {kX, kX},         {kY, kY},                                              // circles, goal
    {kTheta, kTheta}, {kV, kTheta},     {kV + 1, kTheta},                    // kinematics
    {kV, kV},         {kV + 1, kV},     {kV + 2, kV},     {kV + 1, kV + 1},  // v̇, N, F
    {kV + 2, kV + 1}, {kV + 2, kV + 2}, {kU, kU},         {kU + 1, kU + 1},  // ball, rate
    {kU + 2, kU + 2},
};

}  // namespace

// The defect rows' second derivatives (multipliers `lambda`): through T F(z_p) at every point.
void CollocationTranscription::Impl::addDefectHessian(const double* x, const double* lambda) const {
  for (int k = 0; k < K; ++k) {
    const double T = x[intervalDurationIndex(k)];
    const double tau = interval_tau[k];
    // A waypoint knot's terms through the next segment's T go apart (duration_cross_next).
    const bool after_waypoint = isWaypointKnot(k);
    const Eigen::Map<const Vec6> simpson(lambda + interval_rows * k),
        hermite(lambda + interval_rows * k + 6);
    for (int j = 0; j < 3; ++j) {
      const int p = 2 * k + j;
      // ∂g/∂T = Σ rate τ F: weights of F in λᵀ∂g/∂T.
      const Vec6 w_dT = tau * (kSimpsonRate[j] * simpson + kHermiteRate[j] * hermite);
      addDynamicsHessian(*vehicle, point(x, p), T * w_dT, H[p]);
      (j == 0 && after_waypoint ? duration_cross_next[p] : duration_cross[p]) +=
          J[p].transpose() * w_dT;
    }
  }
}

// Point p's reaction and no-slip rows (multipliers from l on): the v–v block, and the ball's
// U–U diagonal. Returns the multipliers after them.
const double* CollocationTranscription::Impl::addWheelHessian(int p, const Vec3& v,
                                                              const double* l) const {
  const Vehicle& veh = *vehicle;
  Mat3 Hv = Mat3::Zero();                                                  // v–v block
  for (int i = 0; i < 3; ++i) Hv += l[i] * reactionOffsetHessian(veh, i);  // N_i or f_i rows
  l += 3;
  if (setup.condition == ReactionConstraintKind::Ball) {
    const Vec3 f = reactionOffset(veh, v) - Vec3::Constant(reaction_floor);
    const Mat3 df = reactionOffsetJacobian(veh, v);
    const Vec3& c_norm = veh.CNRowNorms();
    for (int i = 0; i < 3; ++i) {
      const double ls = l[i] / ball_scale(i);
      Hv += ls * 2 * (df.row(i).transpose() * df.row(i) + f(i) * reactionOffsetHessian(veh, i));
      const double u_diag = -2 * ls * c_norm(i) * c_norm(i);
      for (int a = 0; a < 3; ++a) H[p](kU + a, kU + a) += u_diag;
    }
    l += 3;
  }
  if (friction) {
    // rows μN − F (l[0..2]) and μN + F (l[3..5])
    Vec3 traction_weight;
    for (int i = 0; i < 3; ++i) {
      Hv += mu * (l[i] + l[3 + i]) * reactionOffsetHessian(veh, i);
      traction_weight(i) = l[3 + i] - l[i];
    }
    Hv += tractionHessian(veh, traction_weight);
    l += 6;
  }
  H[p].block<3, 3>(kV, kV) += Hv;
  return l;
}

// Point p's clearance rows (multipliers from l on): circles' x–x and y–y, hulls' φ blocks.
void CollocationTranscription::Impl::addClearanceHessian(const double* x, const CollocationPoint& z,
                                                         int p, const double* l) const {
  for (int circle_id : point_circles[p]) {
    const double rho = circles[circle_id].radius + keep_out;
    H[p](kX, kX) += *l / rho;
    H[p](kY, kY) += *l / rho;
    ++l;
  }
  for (int q : point_hulls[p]) {
    const double phi = x[angleIndex(p, q)], c = std::cos(phi), s = std::sin(phi);
    Vec3& block = angle_block[(p - 1) * Q + q];
    for (const Vector2d& vertex : hulls[q]) {
      const Vector2d d(z(kX) - vertex(0), z(kY) - vertex(1));
      block(0) += *l * (-c * d(0) - s * d(1));
      block(1) += *l * (-s);
      block(2) += *l * c;
      ++l;
    }
  }
}

void CollocationTranscription::Impl::accumulateHessian(const double* x, double sigma,
                                                       const double* lambda) const {
  evaluatePoints(x);
  for (int p = 0; p < P; ++p) {
    H[p].setZero();
    duration_cross[p].setZero();
    duration_cross_next[p].setZero();
  }
  std::fill(angle_block.begin(), angle_block.end(), Vec3::Zero());
  addDefectHessian(x, lambda);
  for (int p = 0; p < P; ++p) {
    const CollocationPoint z = point(x, p);
    const double* l = addWheelHessian(p, z.segment<3>(kV), lambda + pathRowStart(p));
    if (robust) l = addRobustHessian(p, z, l);
    if (p > 0) addClearanceHessian(x, z, p, l);
    tasks.addHessian(p, z, lambda + pathRowStart(p + 1) - tasks.rowCount(p), H[p]);
  }
  {
    const double lg = lambda[goal_row] / setup.goal_position_tolerance;
    H[P - 1](kX, kX) += lg;
    H[P - 1](kY, kY) += lg;
  }
  for (int w = 0; w < S - 1; ++w) {
    const double lw = lambda[waypoint_row + w] / setup.waypoints[w].position_tolerance;
    H[2 * waypoint_knot[w]](kX, kX) += lw;
    H[2 * waypoint_knot[w]](kY, kY) += lw;
  }
  // Control-rate regularisation: w Σ_k ‖U_{k+1} − U_k‖² / (U_max² τ_k).
  for (int k = 0; k < K; ++k) {
    const double c = 2 * sigma * setup.control_rate_weight /
                     (voltage_limit * voltage_limit * setup.interval_fractions[k]);
    for (int a = 0; a < 3; ++a) {
      H[2 * k](kU + a, kU + a) += c;
      H[2 * k + 2](kU + a, kU + a) += c;
    }
    rate_cross[k] = -c;
  }
}

template <class Sink>
void CollocationTranscription::Impl::hessianEntries(Sink& out) const {
  // A midpoint's voltage is (U_k + U_{k+1})/2: its U–U block (diagonal) folds into the knots'
  // blocks and their cross block with weights 1/4, its T–U row into the knots' with 1/2.
  for (int p = 0; p < P; ++p) {
    const int base = pointIndex(p);
    const bool knot = p % 2 == 0;
    for (const auto& rc : kPointHessianPattern) {
      if (rc[0] < kU) {
        out.add(base + rc[0], base + rc[1], H[p](rc[0], rc[1]));
      } else if (knot) {
        double h = H[p](rc[0], rc[1]);
        if (p > 0) h += 0.25 * H[p - 1](rc[0], rc[1]);
        if (p + 1 < P) h += 0.25 * H[p + 1](rc[0], rc[1]);
        out.add(base + rc[0], base + rc[1], h);
      }
    }
    if (tasks.hasPoseCurvature())  // point_at: the x–y–θ block's off-diagonal entries
      for (const auto& rc :
           {std::make_pair(kY, kX), std::make_pair(kTheta, kX), std::make_pair(kTheta, kY)})
        out.add(base + rc.first, base + rc.second, H[p](rc.first, rc.second));
    if (tasks.hasVoltageCurvature()) {  // acceleration caps: v–U and the U–U off the diagonal
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const double h = H[p](kU + a, kV + b);
          if (knot) {
            out.add(base + kU + a, base + kV + b, h);
          } else {  // the midpoint's voltage is half of each neighbouring knot's
            out.add(base + kV + b, pointIndex(p - 1) + kU + a, 0.5 * h);
            out.add(pointIndex(p + 1) + kU + a, base + kV + b, 0.5 * h);
          }
        }
      if (knot)
        for (int a = 1; a < 3; ++a)
          for (int b = 0; b < a; ++b) {
            double h = H[p](kU + a, kU + b);
            if (p > 0) h += 0.25 * H[p - 1](kU + a, kU + b);
            if (p + 1 < P) h += 0.25 * H[p + 1](kU + a, kU + b);
            out.add(base + kU + a, base + kU + b, h);
          }
    }
    // T–z entries: the duration of the point's interval (a knot's: the one ending there; knot
    // 0: interval 0), and at a waypoint knot also the next segment's, with the next midpoint's
    // voltage terms.
    const int own_T = segmentDurationIndex(point_segment(p));
    const bool waypoint = knot && isWaypointKnot(p / 2);
    for (int col = kTheta; col < kPointSize; ++col) {
      if (col < kU) {
        out.add(own_T, base + col, duration_cross[p](col));
      } else if (knot) {
        double h = duration_cross[p](col);
        if (p > 0) h += 0.5 * duration_cross[p - 1](col);
        if (p + 1 < P && !waypoint) h += 0.5 * duration_cross[p + 1](col);
        out.add(own_T, base + col, h);
      }
    }
    if (waypoint) {
      const int next_T = segmentDurationIndex(interval_segment[p / 2]);
      for (int col = kTheta; col < kPointSize; ++col) {
        double h = duration_cross_next[p](col);
        if (col >= kU) h += 0.5 * duration_cross[p + 1](col);
        out.add(next_T, base + col, h);
      }
    }
  }
  for (int k = 0; k < K; ++k)
    for (int a = 0; a < 3; ++a)
      out.add(knotIndex(k + 1) + kU + a, knotIndex(k) + kU + a,
              rate_cross[k] + 0.25 * H[2 * k + 1](kU + a, kU + a));
  if (tasks.hasVoltageCurvature())  // the rest of the midpoints' U–U blocks between the knots
    for (int k = 0; k < K; ++k)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          if (a != b)
            out.add(knotIndex(k + 1) + kU + a, knotIndex(k) + kU + b,
                    0.25 * H[2 * k + 1](kU + a, kU + b));
  for (int p = 1; p < P; ++p) {
    for (int q = 0; q < Q; ++q) {
      const Vec3& block = angle_block[(p - 1) * Q + q];
      const int phi = angleIndex(p, q);
      out.add(phi, phi, block(0));
      out.add(phi, pointIndex(p) + kX, block(1));
      out.add(phi, pointIndex(p) + kY, block(2));
    }
  }
  if (robust) robustHessianEntries(out);
}

int CollocationTranscription::Impl::countHessianNonzeros() const {
  CountSink count;
  hessianEntries(count);
  return count.nonzeros;
}

void CollocationTranscription::hessianStructure(int* rows, int* cols) const {
  StructureSink sink{rows, cols};
  impl_->hessianEntries(sink);
}

void CollocationTranscription::hessianValues(const double* x, double objective_factor,
                                             const double* multipliers, double* values) const {
  impl_->accumulateHessian(x, objective_factor, multipliers);
  EntryValueSink sink{values};
  impl_->hessianEntries(sink);
}

}  // namespace omniplan
