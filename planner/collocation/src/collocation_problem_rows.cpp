// The transcription's constraint rows: Hermite–Simpson defects, reactions (Theorem 1 or the
// Theorem 2 ball), no-slip, clearance, goal and tangent-circle rows. One traversal produces g,
// the Jacobian's values and its sparsity, so values and structure cannot drift apart.
#include <cmath>
#include <vector>

#include "collocation_problem_impl.hpp"
#include "collocation_problem_robust.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/model_hessians.hpp"

namespace omniplan {

namespace {

// Columns of z that defect component c depends on: its own state and the arguments of F_c.
struct ColumnList {
  int size;
  int columns[6];
};
constexpr ColumnList kDefectColumns[6] = {
    {4, {0, 2, 3, 4}},        // ẋ = v1 cos θ − v2 sin θ
    {4, {1, 2, 3, 4}},        // ẏ = v1 sin θ + v2 cos θ
    {2, {2, 5}},              // θ̇ = v3 / Λ
    {6, {3, 4, 5, 6, 7, 8}},  // v̇ = (A^v v) v3/Λ + B^v v + C^v U
    {6, {3, 4, 5, 6, 7, 8}},
    {6, {3, 4, 5, 6, 7, 8}},
};

}  // namespace

void dynamicsWithJacobian(const Vehicle& vehicle, const CollocationPoint& z, Vec6& F, Mat69& J) {
  const double theta = z(kTheta);
  const Vec3 v = z.segment<3>(kV), U = z.segment<3>(kU);
  F.head<3>() = poseRate(vehicle, theta, v);
  F.tail<3>() = vdot(vehicle, v, U);
  J.setZero();
  J.block<3, 4>(0, kTheta) = poseRateJacobian(vehicle, theta, v);
  Mat3 dvdot_dv, dvdot_dU;
  vdotJacobian(vehicle, v, dvdot_dv, dvdot_dU);
  J.block<3, 3>(3, kV) = dvdot_dv;
  J.block<3, 3>(3, kU) = dvdot_dU;
}

// The 12 defect rows of interval k (6 Simpson, then 6 Hermite), from the evaluated points.
template <class Sink>
void CollocationTranscription::Impl::defectRows(const double* x, int k, Sink& out) const {
  const int t_col = intervalDurationIndex(k);  // T, or its segment's T_s
  const double T = x[t_col];
  const double tau = interval_tau[k];
  const int pts[3] = {2 * k, 2 * k + 1, 2 * k + 2};
  for (int hermite = 0; hermite < 2; ++hermite) {
    const double* identity = hermite ? kHermiteIdentity : kSimpsonIdentity;
    const double* rate = hermite ? kHermiteRate : kSimpsonRate;
    for (int c = 0; c < 6; ++c) {
      const int row = interval_rows * k + 6 * hermite + c;
      double g = 0, dg_dT = 0;
      for (int j = 0; j < 3; ++j) {
        const int p = pts[j];
        const double w = rate[j] * tau;  // coefficient of T F_c(z_p)
        g += identity[j] * x[pointIndex(p) + c] + w * T * F[p](c);
        dg_dT += w * F[p](c);
      }
      // Columns: the knots' (state and voltage, the midpoint's voltage folded in), then the
      // midpoint's state.
      const ColumnList& cols = kDefectColumns[c];
      const double w_mid = rate[1] * tau * T;
      for (int j = 0; j < 3; j += 2) {
        const int p = pts[j];
        const double w = rate[j] * tau * T;
        for (int i = 0; i < cols.size; ++i) {
          const int col = cols.columns[i];
          double d = (col == c ? identity[j] : 0.0) + w * J[p](c, col);
          if (col >= kU) d += 0.5 * w_mid * J[pts[1]](c, col);
          out.add(row, pointIndex(p) + col, d);
        }
      }
      if (rate[1] == 0.0) {  // the Hermite row's midpoint enters through its state only
        out.add(row, pointIndex(pts[1]) + c, identity[1]);
      } else {
        for (int i = 0; i < cols.size; ++i) {
          const int col = cols.columns[i];
          if (col >= kU) continue;
          out.add(row, pointIndex(pts[1]) + col,
                  (col == c ? identity[1] : 0.0) + w_mid * J[pts[1]](c, col));
        }
      }
      out.add(row, t_col, dg_dT);
      out.value(row, g);
    }
  }
}

// Point p's reaction rows (Theorem 1, or the Theorem 2 ball) and no-slip rows, from `row` on.
template <class Sink>
void CollocationTranscription::Impl::wheelRows(const CollocationPoint& z, int p, int& row,
                                               Sink& out) const {
  const Vehicle& veh = *vehicle;
  const Vec3 v = z.segment<3>(kV), U = z.segment<3>(kU);
  const int base = pointIndex(p);
  Mat3 dN_dv, dN_dU;
  const Vec3 N = reactionsWithJacobian(veh, v, U, dN_dv, dN_dU);
  if (setup.condition == ReactionConstraintKind::Exact) {
    // Theorem 1: N_i(v, U) − ε ≥ 0.
    for (int i = 0; i < 3; ++i, ++row) {
      for (int l = 0; l < 3; ++l) out.add(row, base + kV + l, dN_dv(i, l));
      for (int l = 0; l < 3; ++l) addPointColumn(out, row, p, kU + l, dN_dU(i, l));
      out.value(row, N(i) - reaction_floor);
    }
  } else {
    // Theorem 2 ball, smooth: f_i^ε ≥ 0 and ((f_i^ε)² − ‖c_i‖²‖U‖²)/(D^N_i g) ≥ 0.
    const Vec3 f = reactionOffset(veh, v) - Vec3::Constant(reaction_floor);
    for (int i = 0; i < 3; ++i, ++row) {
      for (int l = 0; l < 3; ++l) out.add(row, base + kV + l, dN_dv(i, l));
      out.value(row, f(i));
    }
    const Vec3& c_norm = veh.CNRowNorms();
    for (int i = 0; i < 3; ++i, ++row) {
      const double s = 1.0 / ball_scale(i);
      const double c2 = c_norm(i) * c_norm(i);
      for (int l = 0; l < 3; ++l) out.add(row, base + kV + l, 2 * f(i) * dN_dv(i, l) * s);
      for (int l = 0; l < 3; ++l) addPointColumn(out, row, p, kU + l, -2 * c2 * U(l) * s);
      out.value(row, (f(i) * f(i) - c2 * U.squaredNorm()) * s);
    }
  }
  if (friction) {
    // μ N_i − F_i ≥ 0 and μ N_i + F_i ≥ 0.
    Mat3 dF_dv, dF_dU;
    const Vec3 Ft = tractionWithJacobian(veh, v, U, dF_dv, dF_dU);
    for (int sign = -1; sign <= 1; sign += 2) {
      for (int i = 0; i < 3; ++i, ++row) {
        for (int l = 0; l < 3; ++l)
          out.add(row, base + kV + l, mu * dN_dv(i, l) + sign * dF_dv(i, l));
        for (int l = 0; l < 3; ++l)
          addPointColumn(out, row, p, kU + l, mu * dN_dU(i, l) + sign * dF_dU(i, l));
        out.value(row, mu * N(i) + sign * Ft(i) - setup.friction_margin_extra);
      }
    }
  }
}

// Point p's clearance rows (p ≥ 1: the start's clearance is the map's business), from `row` on.
template <class Sink>
void CollocationTranscription::Impl::clearanceRows(const double* x, const CollocationPoint& z,
                                                   int p, int& row, Sink& out) const {
  const int base = pointIndex(p);
  const Vector2d position(z(kX), z(kY));
  for (int circle_id : point_circles[p]) {
    const CircleObstacle& circle = circles[circle_id];
    // (‖p − c‖² − ρ²)/(2ρ) ≥ 0 with ρ = r + footprint + margin: smooth everywhere, ≈ distance.
    const double rho = circle.radius + keep_out;
    const Vector2d d = position - circle.center;
    out.add(row, base + kX, d(0) / rho);
    out.add(row, base + kY, d(1) / rho);
    out.value(row, (d.squaredNorm() - rho * rho) / (2 * rho));
    ++row;
  }
  for (int q : point_hulls[p]) {
    // Separating line with normal n(φ) = (cos φ, sin φ): n·(p − V_j) ≥ footprint + margin for
    // every vertex V_j. Feasible in φ iff the distance from p to the convex hull is ≥ that.
    const int phi_col = angleIndex(p, q);
    const double phi = x[phi_col], c = std::cos(phi), s = std::sin(phi);
    for (const Vector2d& vertex : hulls[q]) {
      const Vector2d d = position - vertex;
      out.add(row, base + kX, c);
      out.add(row, base + kY, s);
      out.add(row, phi_col, -s * d(0) + c * d(1));
      out.value(row, c * d(0) + s * d(1) - keep_out);
      ++row;
    }
  }
}

// The goal disk, the tangent-circle rows and the waypoint disks.
template <class Sink>
void CollocationTranscription::Impl::goalRows(const double* x, Sink& out) const {
  // Goal disk at the last knot: (‖p − goal‖² − tol²)/(2 tol) ≤ 0.
  {
    const int row = goal_row;
    const int base = pointIndex(P - 1);
    const double tol = setup.goal_position_tolerance;
    const Vector2d d(x[base + kX] - goal(0), x[base + kY] - goal(1));
    out.add(row, base + kX, d(0) / tol);
    out.add(row, base + kY, d(1) / tol);
    out.value(row, (d.squaredNorm() - tol * tol) / (2 * tol));
  }
  // Tangent-heading circle through the start (cross-checks only): v1 = 0 and v3 = (Λ/R) v2, so
  // θ̇ = v2/R and S stays on the circle of radius R that the start state is tangent to. At the
  // knots only: with voltages linear on each interval, rows at the midpoints too would leave
  // more equations than unknowns.
  int row = goal_row + 1;
  for (int p = circle_first_point; p <= circle_last_point; p += 2) {
    const int base = pointIndex(p);
    const double ratio = vehicle->lambda() / setup.tangent_circle_radius;
    out.add(row, base + kV, 1.0);
    out.value(row, x[base + kV]);
    ++row;
    out.add(row, base + kV + 1, -ratio);
    out.add(row, base + kV + 2, 1.0);
    out.value(row, x[base + kV + 2] - ratio * x[base + kV + 1]);
    ++row;
  }
  // Waypoint disks at their knots, as the goal's: (‖p − w‖² − tol²)/(2 tol) ≤ 0.
  for (int w = 0; w < S - 1; ++w) {
    const CollocationSetup::WaypointKnot& waypoint = setup.waypoints[w];
    const int base = knotIndex(waypoint_knot[w]);
    const double tol = waypoint.position_tolerance;
    const Vector2d d(x[base + kX] - waypoint.position(0), x[base + kY] - waypoint.position(1));
    out.add(waypoint_row + w, base + kX, d(0) / tol);
    out.add(waypoint_row + w, base + kY, d(1) / tol);
    out.value(waypoint_row + w, (d.squaredNorm() - tol * tol) / (2 * tol));
  }
}

// Point p's task rows (the last of its path rows): every column is the point's own (x, v, U),
// a midpoint's voltages the knots' mean.
template <class Sink>
void CollocationTranscription::Impl::taskRows(const CollocationPoint& z, int p, Sink& out) const {
  int row = pathRowStart(p + 1) - tasks.rowCount(p);
  for (int r = 0; r < tasks.rowCount(p); ++r, ++row) {
    const CollocationTaskRows::Row t = tasks.row(p, r, z);
    for (int i = 0; i < t.count; ++i) addPointColumn(out, row, p, t.columns[i], t.gradient[i]);
    out.value(row, t.value);
  }
}

// Every constraint row: out.value(row, g) and out.add(row, column, ∂g/∂x_column), in row order.
template <class Sink>
void CollocationTranscription::Impl::rows(const double* x, Sink& out) const {
  evaluatePoints(x);
  for (int k = 0; k < K; ++k) defectRows(x, k, out);
  for (int p = 0; p < P; ++p) {
    const CollocationPoint z = point(x, p);
    int row = pathRowStart(p);
    wheelRows(z, p, row, out);
    if (robust) robustRows(z, p, row, out);
    if (p > 0) clearanceRows(x, z, p, row, out);
    taskRows(z, p, out);
  }
  goalRows(x, out);
}

int CollocationTranscription::Impl::countJacobianNonzeros() const {
  const std::vector<double> zeros(n, 0.0);
  CountSink count;
  rows(zeros.data(), count);
  return count.nonzeros;
}

void CollocationTranscription::constraintValues(const double* x, double* g) const {
  ValueSink sink{g};
  impl_->rows(x, sink);
}

void CollocationTranscription::jacobianStructure(int* rows, int* cols) const {
  const std::vector<double> zeros(impl_->n, 0.0);
  StructureSink sink{rows, cols};
  impl_->rows(zeros.data(), sink);
}

void CollocationTranscription::jacobianValues(const double* x, double* values) const {
  EntryValueSink sink{values};
  impl_->rows(x, sink);
}

Eigen::Matrix<double, 6, 1> collocationDynamics(const Vehicle& vehicle, const CollocationPoint& z) {
  Vec6 F;
  Mat69 J;
  dynamicsWithJacobian(vehicle, z, F, J);
  return F;
}

}  // namespace omniplan
