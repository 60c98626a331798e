// Separated Hermite–Simpson transcription of the minimum-time problem and its Ipopt TNLP.
// Every derivative is analytic; the row traversal that produces g also produces the Jacobian and
// its sparsity, so values and structure cannot drift apart.
#include "collocation_problem.hpp"

#include <IpIpoptApplication.hpp>
#include <IpIpoptData.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "kkt_factorization.hpp"
#include "omniplan/constraints/clearance.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"

namespace omniplan {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat69 = Eigen::Matrix<double, 6, 9>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Eigen::Vector2d;

constexpr double kInfinity = 1e19;  // Ipopt's default nlp_{lower,upper}_bound_inf
constexpr int kPointSize = 9;

// Index of each variable inside z = (x, y, θ, v1, v2, v3, U1, U2, U3).
enum : int { kX = 0, kY = 1, kTheta = 2, kV = 3, kU = 6 };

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

// Hermite–Simpson weights per point of an interval (knot k, midpoint, knot k+1):
// Simpson: z_{k+1} − z_k − (h/6)(F_k + 4F_m + F_{k+1}) = 0
// Hermite: z_m − (z_k + z_{k+1})/2 − (h/8)(F_k − F_{k+1}) = 0, with h = τ_k T.
constexpr double kSimpsonIdentity[3] = {-1.0, 0.0, 1.0};
constexpr double kSimpsonRate[3] = {-1.0 / 6.0, -4.0 / 6.0, -1.0 / 6.0};
constexpr double kHermiteIdentity[3] = {-0.5, 1.0, -0.5};
constexpr double kHermiteRate[3] = {-1.0 / 8.0, 0.0, 1.0 / 8.0};

// F(z) = (ẋ, ẏ, θ̇, v̇) with ∂F/∂z.
void dynamicsWithJacobian(const Vehicle& vehicle, const CollocationPoint& z, Vec6& F, Mat69& J) {
  const double theta = z(kTheta), c = std::cos(theta), s = std::sin(theta);
  const Vec3 v = z.segment<3>(kV), U = z.segment<3>(kU);
  F(0) = v(0) * c - v(1) * s;
  F(1) = v(0) * s + v(1) * c;
  F(2) = v(2) / vehicle.lambda();
  F.tail<3>() = vdot(vehicle, v, U);
  J.setZero();
  J(0, kTheta) = -v(0) * s - v(1) * c;
  J(0, kV) = c;
  J(0, kV + 1) = -s;
  J(1, kTheta) = v(0) * c - v(1) * s;
  J(1, kV) = s;
  J(1, kV + 1) = c;
  J(2, kV + 2) = 1.0 / vehicle.lambda();
  Mat3 dvdot_dv, dvdot_dU;
  vdotJacobian(vehicle, v, dvdot_dv, dvdot_dU);
  J.block<3, 3>(3, kV) = dvdot_dv;
  J.block<3, 3>(3, kU) = dvdot_dU;
}

// Σ_j w_j ∇²[(A_j·v) v3/Λ]: the constant Hessian of the bilinear terms of v̇ (A = A^v) or of
// f (A = A^N, the paper's A^df), ∂²/∂v_l∂v_n = (A_jl δ_n3 + A_jn δ_l3)/Λ.
Mat3 bilinearHessian(const Mat3& A, const Vec3& weights, double lambda) {
  const Eigen::RowVector3d a = weights.transpose() * A / lambda;
  Mat3 H;
  H << 0, 0, a(0), 0, 0, a(1), a(0), a(1), 2 * a(2);
  return H;
}

// Adds Σ_c w_c ∇²F_c(z) to H (full symmetric 9×9).
void addDynamicsHessian(const Vehicle& vehicle, const CollocationPoint& z, const Vec6& w, Mat9& H) {
  const double theta = z(kTheta), c = std::cos(theta), s = std::sin(theta);
  const double v1 = z(kV), v2 = z(kV + 1);
  H(kTheta, kTheta) += w(0) * (-v1 * c + v2 * s) + w(1) * (-v1 * s - v2 * c);
  const double theta_v1 = -w(0) * s + w(1) * c;
  const double theta_v2 = -w(0) * c - w(1) * s;
  H(kTheta, kV) += theta_v1;
  H(kV, kTheta) += theta_v1;
  H(kTheta, kV + 1) += theta_v2;
  H(kV + 1, kTheta) += theta_v2;
  H.block<3, 3>(kV, kV) += bilinearHessian(vehicle.Av(), w.tail<3>(), vehicle.lambda());
}

// Σ_i w_i ∇²F_i of the roller tractions F_i = (c1 U_i − c2 χ̇_i − λ² χ̈_i)/(R sin γ_i): only
// χ̈ = Σ v̇ is nonlinear, so this is Σ_j ω_j ∇²v̇_j with ω = −λ² Σᵀ (w ∘ scale).
Mat3 tractionHessian(const Vehicle& vehicle, const Vec3& w) {
  const Vec3 omega = -vehicle.params().wheel_spin_inertia *
                     (vehicle.sigma().transpose() * w.cwiseProduct(vehicle.rollerScale()));
  return bilinearHessian(vehicle.Av(), omega, vehicle.lambda());
}

// Convex vertices (counterclockwise) of a box.
std::vector<Vector2d> boxVertices(const BoxObstacle& box) {
  return {box.min, Vector2d(box.max(0), box.min(1)), box.max, Vector2d(box.min(0), box.max(1))};
}

// Jacobian traversal sinks.
struct CountSink {
  int nonzeros = 0;
  void value(int, double) {}
  void add(int, int, double) { ++nonzeros; }
};
struct StructureSink {
  int* rows;
  int* cols;
  int n = 0;
  void value(int, double) {}
  void add(int r, int c, double) {
    rows[n] = r;
    cols[n] = c;
    ++n;
  }
};
struct ValueSink {
  double* g;
  void value(int r, double v) { g[r] = v; }
  void add(int, int, double) {}
};
struct JacobianSink {
  double* values;
  int n = 0;
  void value(int, double) {}
  void add(int, int, double v) { values[n++] = v; }
};

// Hessian entry sinks.
struct HessianCountSink {
  int nonzeros = 0;
  void add(int, int, double) { ++nonzeros; }
};
struct HessianStructureSink {
  int* rows;
  int* cols;
  int n = 0;
  void add(int r, int c, double) {
    rows[n] = r;
    cols[n] = c;
    ++n;
  }
};
struct HessianValueSink {
  double* values;
  int n = 0;
  void add(int, int, double v) { values[n++] = v; }
};

// Lower-triangular (row ≥ col) entries of one point's 9×9 block that can be nonzero.
constexpr int kPointHessianPattern[][2] = {
    {kX, kX},         {kY, kY},                                              // circles, goal
    {kTheta, kTheta}, {kV, kTheta},     {kV + 1, kTheta},                    // kinematics
    {kV, kV},         {kV + 1, kV},     {kV + 2, kV},     {kV + 1, kV + 1},  // v̇, N, F
    {kV + 2, kV + 1}, {kV + 2, kV + 2}, {kU, kU},         {kU + 1, kU + 1},  // ball, rate
    {kU + 2, kU + 2},
};

}  // namespace

struct CollocationTranscription::Impl {
  std::shared_ptr<const Vehicle> vehicle;
  CollocationSetup setup;
  Vector2d bounds_min, bounds_max;
  MapStart start;
  Vector2d goal;
  bool goal_stop = true;
  double voltage_limit = 0;   // U_max
  double reaction_floor = 0;  // ε + extra margin
  bool friction = false;
  double mu = 0;
  double keep_out = 0;  // footprint radius + clearance margin
  std::vector<CircleObstacle> circles;
  std::vector<std::vector<Vector2d>> hulls;  // boxes, then polygons
  Vec3 ball_scale;                           // per-wheel scale of the squared ball rows: D^N_i g

  int K = 0, P = 0, Q = 0;  // intervals, points, hulls
  int interval_rows = 12;   // 6 Simpson, 6 Hermite
  int reaction_rows = 3, friction_rows = 0;
  int n = 0, m = 0, jac_nonzeros = 0, hess_nonzeros = 0;
  int goal_row = 0;
  int circle_first_point = 0, circle_last_point = -1;  // points with the tangent-circle rows
  // Per point: the circles and hulls with clearance rows there, and the first path row (one
  // entry more: the goal row). Angles of hulls without rows at a point are fixed at 0.
  std::vector<std::vector<int>> point_circles, point_hulls;
  std::vector<int> row_start;
  std::vector<char> angle_used;  // per (p − 1) Q + q

  // Scratch reused by every evaluation (sized once).
  mutable std::vector<Vec6> F;
  mutable std::vector<Mat69> J;
  mutable std::vector<Mat9> H;
  mutable std::vector<Eigen::Matrix<double, 9, 1>> duration_cross;  // ∂²L/∂T∂z_p
  mutable std::vector<Vec3> angle_block;  // per (p ≥ 1, q): (∂²/∂φ², ∂²/∂φ∂x, ∂²/∂φ∂y)
  mutable std::vector<double> rate_cross;  // per interval: ∂²L/∂U_{k+1,i}∂U_{k,i} (same for i)

  // Knots carry (x, y, θ, v, U), 9 variables; midpoints only their state (6): their voltages are
  // the mean of the two knots', so the voltages are linear on each interval, as replayed.
  static constexpr int kIntervalSize = kPointSize + 6;
  int pointIndex(int p) const { return kIntervalSize * (p / 2) + (p % 2 ? kPointSize : 0); }
  int knotIndex(int k) const { return kIntervalSize * k; }
  int durationIndex() const { return kIntervalSize * K + kPointSize; }
  int angleIndex(int p, int q) const { return durationIndex() + 1 + (p - 1) * Q + q; }
  int pathRowStart(int p) const { return row_start[p]; }
  CollocationPoint point(const double* x, int p) const {
    CollocationPoint z;
    z.head<6>() = Eigen::Map<const Vec6>(x + pointIndex(p));
    if (p % 2 == 0)
      z.tail<3>() = Eigen::Map<const Vec3>(x + pointIndex(p) + kU);
    else
      z.tail<3>() = 0.5 * (Eigen::Map<const Vec3>(x + pointIndex(p - 1) + kU) +
                           Eigen::Map<const Vec3>(x + pointIndex(p + 1) + kU));
    return z;
  }
  // ∂g/∂z_p(j) = value, routed to the variables: a midpoint voltage is half of each knot's.
  template <class Sink>
  void addPointColumn(Sink& out, int row, int p, int j, double value) const {
    if (p % 2 == 0 || j < kU) {
      out.add(row, pointIndex(p) + j, value);
    } else {
      out.add(row, pointIndex(p - 1) + j, 0.5 * value);
      out.add(row, pointIndex(p + 1) + j, 0.5 * value);
    }
  }

  void evaluatePoints(const double* x) const {
    for (int p = 0; p < P; ++p) dynamicsWithJacobian(*vehicle, point(x, p), F[p], J[p]);
  }

  template <class Sink>
  void rows(const double* x, Sink& out) const;
  template <class Sink>
  void hessianEntries(Sink& out) const;
  void accumulateHessian(const double* x, double sigma, const double* lambda) const;
};

// Every constraint row: out.value(row, g) and out.add(row, column, ∂g/∂x_column).
template <class Sink>
void CollocationTranscription::Impl::rows(const double* x, Sink& out) const {
  evaluatePoints(x);
  const double T = x[durationIndex()];
  const int t_col = durationIndex();
  // Defects.
  for (int k = 0; k < K; ++k) {
    const double tau = setup.interval_fractions[k];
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
  // Path constraints.
  const Vehicle& veh = *vehicle;
  for (int p = 0; p < P; ++p) {
    const CollocationPoint z = point(x, p);
    const Vec3 v = z.segment<3>(kV), U = z.segment<3>(kU);
    const int base = pointIndex(p);
    int row = pathRowStart(p);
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
    if (p == 0) continue;  // the start is fixed: its clearance is the map's business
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
}

void CollocationTranscription::Impl::accumulateHessian(const double* x, double sigma,
                                                       const double* lambda) const {
  evaluatePoints(x);
  for (int p = 0; p < P; ++p) {
    H[p].setZero();
    duration_cross[p].setZero();
  }
  std::fill(angle_block.begin(), angle_block.end(), Vec3::Zero());
  const double T = x[durationIndex()];
  for (int k = 0; k < K; ++k) {
    const double tau = setup.interval_fractions[k];
    const Eigen::Map<const Vec6> simpson(lambda + interval_rows * k),
        hermite(lambda + interval_rows * k + 6);
    for (int j = 0; j < 3; ++j) {
      const int p = 2 * k + j;
      // ∂g/∂T = Σ rate τ F: weights of F in λᵀ∂g/∂T.
      const Vec6 w_dT = tau * (kSimpsonRate[j] * simpson + kHermiteRate[j] * hermite);
      addDynamicsHessian(*vehicle, point(x, p), T * w_dT, H[p]);
      duration_cross[p] += J[p].transpose() * w_dT;
    }
  }
  const Vehicle& veh = *vehicle;
  for (int p = 0; p < P; ++p) {
    const CollocationPoint z = point(x, p);
    const Vec3 v = z.segment<3>(kV);
    const double* l = lambda + pathRowStart(p);
    Mat3 Hv = Mat3::Zero();  // v–v block
    if (setup.condition == ReactionConstraintKind::Exact) {
      for (int i = 0; i < 3; ++i) Hv += l[i] * reactionOffsetHessian(veh, i);
      l += 3;
    } else {
      for (int i = 0; i < 3; ++i) Hv += l[i] * reactionOffsetHessian(veh, i);
      l += 3;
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
    if (p == 0) continue;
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
  {
    const double lg = lambda[goal_row] / setup.goal_position_tolerance;
    H[P - 1](kX, kX) += lg;
    H[P - 1](kY, kY) += lg;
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
    for (int col = kTheta; col < kPointSize; ++col) {
      if (col < kU) {
        out.add(durationIndex(), base + col, duration_cross[p](col));
      } else if (knot) {
        double h = duration_cross[p](col);
        if (p > 0) h += 0.5 * duration_cross[p - 1](col);
        if (p + 1 < P) h += 0.5 * duration_cross[p + 1](col);
        out.add(durationIndex(), base + col, h);
      }
    }
  }
  for (int k = 0; k < K; ++k)
    for (int a = 0; a < 3; ++a)
      out.add(knotIndex(k + 1) + kU + a, knotIndex(k) + kU + a,
              rate_cross[k] + 0.25 * H[2 * k + 1](kU + a, kU + a));
  for (int p = 1; p < P; ++p) {
    for (int q = 0; q < Q; ++q) {
      const Vec3& block = angle_block[(p - 1) * Q + q];
      const int phi = angleIndex(p, q);
      out.add(phi, phi, block(0));
      out.add(phi, pointIndex(p) + kX, block(1));
      out.add(phi, pointIndex(p) + kY, block(2));
    }
  }
}

CollocationTranscription::CollocationTranscription(const Map& map, const CollocationSetup& setup)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  if (!map.vehicle) throw InputError("map.vehicle", "missing");
  if (setup.interval_fractions.empty())
    throw InputError("refinement.intervals", "at least one interval is needed");
  double total = 0;
  for (double tau : setup.interval_fractions) {
    if (!(tau > 0)) throw InputError("refinement.intervals", "interval fractions must be > 0");
    total += tau;
  }
  if (std::abs(total - 1.0) > 1e-9)
    throw InputError("refinement.intervals", "interval fractions must sum to 1");
  if (!(setup.goal_position_tolerance > 0))
    throw InputError("map.goal.position_tolerance", "must be > 0");
  d.vehicle = map.vehicle;
  d.setup = setup;
  d.bounds_min = map.bounds_min;
  d.bounds_max = map.bounds_max;
  d.start = map.start;
  d.goal = Vector2d(map.goal.x, map.goal.y);
  d.goal_stop = map.goal.stop;
  d.voltage_limit = map.limits.voltage;
  if (!(d.voltage_limit > 0)) throw InputError("map.limits.voltage", "must be > 0");
  d.reaction_floor = map.limits.reaction_margin + setup.reaction_margin_extra;
  d.friction = map.limits.friction.has_value();
  d.mu = d.friction ? *map.limits.friction : 0.0;
  d.keep_out = map.vehicle->params().footprint_radius + setup.clearance_margin;
  d.circles = map.circles;
  for (const BoxObstacle& box : map.boxes) d.hulls.push_back(boxVertices(box));
  for (const PolygonObstacle& polygon : map.polygons) d.hulls.push_back(polygon.vertices);
  d.ball_scale = map.vehicle->staticReactions().cwiseMax(1.0);

  d.K = static_cast<int>(setup.interval_fractions.size());
  d.P = 2 * d.K + 1;
  d.Q = static_cast<int>(d.hulls.size());
  d.reaction_rows = setup.condition == ReactionConstraintKind::Exact ? 3 : 6;
  d.friction_rows = d.friction ? 6 : 0;
  const int C = static_cast<int>(d.circles.size());
  if (!setup.clearance_obstacles.empty() &&
      static_cast<int>(setup.clearance_obstacles.size()) != d.P)
    throw InputError("refinement.clearance_obstacles", "needs one list per point (2K+1)");
  d.point_circles.assign(d.P, {});
  d.point_hulls.assign(d.P, {});
  d.angle_used.assign((d.P - 1) * d.Q, 0);
  d.row_start.assign(d.P + 1, 0);
  d.row_start[0] = d.interval_rows * d.K;
  for (int p = 0; p < d.P; ++p) {
    int rows = d.reaction_rows + d.friction_rows;
    if (p > 0) {
      std::vector<int> all(C + d.Q);
      for (int o = 0; o < C + d.Q; ++o) all[o] = o;
      const std::vector<int>& ids =
          setup.clearance_obstacles.empty() ? all : setup.clearance_obstacles[p];
      for (int o : ids) {
        if (o < 0 || o >= C + d.Q)
          throw InputError("refinement.clearance_obstacles", "obstacle index out of range");
        if (o < C) {
          d.point_circles[p].push_back(o);
          ++rows;
        } else {
          d.point_hulls[p].push_back(o - C);
          d.angle_used[(p - 1) * d.Q + (o - C)] = 1;
          rows += static_cast<int>(d.hulls[o - C].size());
        }
      }
    }
    d.row_start[p + 1] = d.row_start[p] + rows;
  }
  d.n = d.durationIndex() + 1 + (d.P - 1) * d.Q;
  d.goal_row = d.row_start[d.P];
  if (setup.tangent_circle_radius > 0) {
    d.circle_first_point = 2;
    d.circle_last_point = d.goal_stop ? d.P - 3 : d.P - 1;  // knots where v is not fixed
  }
  const int circle_knots = d.circle_last_point >= d.circle_first_point
                               ? (d.circle_last_point - d.circle_first_point) / 2 + 1
                               : 0;
  d.m = d.goal_row + 1 + 2 * circle_knots;

  d.F.resize(d.P);
  d.J.resize(d.P);
  d.H.assign(d.P, Mat9::Zero());
  d.duration_cross.assign(d.P, CollocationPoint::Zero());
  d.angle_block.assign((d.P - 1) * d.Q, Vec3::Zero());
  d.rate_cross.assign(d.K, 0.0);

  const std::vector<double> zeros(d.n, 0.0);
  CountSink count;
  d.rows(zeros.data(), count);
  d.jac_nonzeros = count.nonzeros;
  HessianCountSink hcount;
  d.hessianEntries(hcount);
  d.hess_nonzeros = hcount.nonzeros;
}

CollocationTranscription::~CollocationTranscription() = default;

int CollocationTranscription::intervals() const {
  return impl_->K;
}
int CollocationTranscription::variables() const {
  return impl_->n;
}
int CollocationTranscription::constraints() const {
  return impl_->m;
}
int CollocationTranscription::jacobianNonzeros() const {
  return impl_->jac_nonzeros;
}
int CollocationTranscription::hessianNonzeros() const {
  return impl_->hess_nonzeros;
}

void CollocationTranscription::scaling(double* x_scaling, double* g_scaling) const {
  const Impl& d = *impl_;
  std::fill(x_scaling, x_scaling + d.n, 1.0);
  for (int k = 0; k <= d.K; ++k)
    for (int a = 0; a < 3; ++a) x_scaling[d.knotIndex(k) + kU + a] = 1.0 / d.voltage_limit;
  std::fill(g_scaling, g_scaling + d.m, 1.0);
  // Reaction and no-slip rows are in newtons: per unit of the static wheel load m g / 3.
  const double load = d.vehicle->params().mass * d.vehicle->params().gravity / 3;
  for (int p = 0; p < d.P; ++p) {
    const int row = d.pathRowStart(p);
    for (int r = 0; r < d.reaction_rows + d.friction_rows; ++r) g_scaling[row + r] = 1.0 / load;
  }
}

void CollocationTranscription::bounds(double* xl, double* xu, double* gl, double* gu) const {
  const Impl& d = *impl_;
  const double U_max = d.voltage_limit;
  for (int p = 0; p < d.P; ++p) {
    double* lo = xl + d.pointIndex(p);
    double* hi = xu + d.pointIndex(p);
    for (int k = 0; k < 2; ++k) {
      lo[k] = d.bounds_min(k) + d.keep_out;
      hi[k] = d.bounds_max(k) - d.keep_out;
      if (lo[k] > hi[k]) lo[k] = hi[k] = 0.5 * (d.bounds_min(k) + d.bounds_max(k));
    }
    for (int k = kTheta; k < kU; ++k) {
      lo[k] = -kInfinity;
      hi[k] = kInfinity;
    }
    if (p % 2) continue;
    for (int k = kU; k < kPointSize; ++k) {
      lo[k] = -U_max;
      hi[k] = U_max;
    }
  }
  // Start state fixed.
  const double start[6] = {d.start.x,    d.start.y,    d.start.theta,
                           d.start.v(0), d.start.v(1), d.start.v(2)};
  for (int k = 0; k < 6; ++k) xl[k] = xu[k] = start[k];
  // Goal course (and rest) at the last knot.
  const int last = d.pointIndex(d.P - 1);
  xl[last + kTheta] = d.setup.goal_theta - d.setup.goal_theta_tolerance;
  xu[last + kTheta] = d.setup.goal_theta + d.setup.goal_theta_tolerance;
  if (d.goal_stop)
    for (int k = kV; k < kU; ++k) xl[last + k] = xu[last + k] = 0.0;
  xl[d.durationIndex()] = d.setup.min_duration;
  xu[d.durationIndex()] = d.setup.max_duration;
  for (int i = d.durationIndex() + 1; i < d.n; ++i) {
    const bool used = d.angle_used[i - d.durationIndex() - 1];
    xl[i] = used ? -kInfinity : 0.0;  // an angle without rows is fixed (Ipopt drops it)
    xu[i] = used ? kInfinity : 0.0;
  }
  for (int r = 0; r < d.interval_rows * d.K; ++r) gl[r] = gu[r] = 0.0;
  for (int r = d.interval_rows * d.K; r < d.goal_row; ++r) {
    gl[r] = 0.0;
    gu[r] = kInfinity;
  }
  gl[d.goal_row] = -kInfinity;
  gu[d.goal_row] = 0.0;
  for (int r = d.goal_row + 1; r < d.m; ++r) gl[r] = gu[r] = 0.0;
}

std::vector<double> CollocationTranscription::pack(const CollocationGuess& guess) const {
  const Impl& d = *impl_;
  if (static_cast<int>(guess.points.size()) != d.P)
    throw InputError("refinement.guess", "needs 2K+1 points");
  std::vector<double> x(d.n, 0.0);
  for (int p = 0; p < d.P; ++p) {
    const int size = p % 2 ? 6 : kPointSize;  // a midpoint's voltage is not a variable
    std::copy(guess.points[p].data(), guess.points[p].data() + size, x.begin() + d.pointIndex(p));
  }
  x[d.durationIndex()] = guess.duration;
  const std::size_t angles = static_cast<std::size_t>((d.P - 1) * d.Q);
  if (guess.separation_angles.size() == angles) {
    std::copy(guess.separation_angles.begin(), guess.separation_angles.end(),
              x.begin() + d.durationIndex() + 1);
    for (std::size_t a = 0; a < angles; ++a)
      if (!d.angle_used[a]) x[d.durationIndex() + 1 + a] = 0.0;
    return x;
  }
  // Normal of the separating line: the nearest-point direction (gradient of the signed
  // distance), or away from the vertex centroid where that is degenerate (inside, on the hull).
  for (int p = 1; p < d.P; ++p) {
    const Vector2d position = guess.points[p].head<2>();
    for (int q = 0; q < d.Q; ++q) {
      if (!d.angle_used[(p - 1) * d.Q + q]) continue;  // fixed at 0
      Vector2d direction = Vector2d::Zero();
      PolygonObstacle polygon;
      polygon.vertices = d.hulls[q];
      const ClearanceValue sd = signedDistance(polygon, position);
      if (sd.value > 0) direction = sd.gradient;
      if (direction.norm() < 0.5) {
        Vector2d centroid = Vector2d::Zero();
        for (const Vector2d& vertex : d.hulls[q]) centroid += vertex;
        centroid /= static_cast<double>(d.hulls[q].size());
        direction = position - centroid;
        if (direction.norm() < 1e-12) direction = Vector2d::UnitX();
      }
      x[d.angleIndex(p, q)] = std::atan2(direction(1), direction(0));
    }
  }
  return x;
}

void CollocationTranscription::unpack(const double* x, CollocationSolution& solution) const {
  const Impl& d = *impl_;
  solution.points.resize(d.P);
  for (int p = 0; p < d.P; ++p) solution.points[p] = d.point(x, p);
  solution.duration = x[d.durationIndex()];
  solution.separation_angles.assign(x + d.durationIndex() + 1, x + d.n);
}

double CollocationTranscription::objective(const double* x) const {
  const Impl& d = *impl_;
  double rate = 0;
  for (int k = 0; k < d.K; ++k) {
    const Vec3 dU = Eigen::Map<const Vec3>(x + d.knotIndex(k + 1) + kU) -
                    Eigen::Map<const Vec3>(x + d.knotIndex(k) + kU);
    rate += dU.squaredNorm() / d.setup.interval_fractions[k];
  }
  return x[d.durationIndex()] +
         d.setup.control_rate_weight * rate / (d.voltage_limit * d.voltage_limit);
}

void CollocationTranscription::objectiveGradient(const double* x, double* gradient) const {
  const Impl& d = *impl_;
  std::fill(gradient, gradient + d.n, 0.0);
  gradient[d.durationIndex()] = 1.0;
  for (int k = 0; k < d.K; ++k) {
    const double c = 2 * d.setup.control_rate_weight /
                     (d.voltage_limit * d.voltage_limit * d.setup.interval_fractions[k]);
    for (int a = 0; a < 3; ++a) {
      const double dU = x[d.knotIndex(k + 1) + kU + a] - x[d.knotIndex(k) + kU + a];
      gradient[d.knotIndex(k + 1) + kU + a] += c * dU;
      gradient[d.knotIndex(k) + kU + a] -= c * dU;
    }
  }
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
  JacobianSink sink{values};
  impl_->rows(x, sink);
}

void CollocationTranscription::hessianStructure(int* rows, int* cols) const {
  HessianStructureSink sink{rows, cols};
  impl_->hessianEntries(sink);
}

void CollocationTranscription::hessianValues(const double* x, double objective_factor,
                                             const double* multipliers, double* values) const {
  impl_->accumulateHessian(x, objective_factor, multipliers);
  HessianValueSink sink{values};
  impl_->hessianEntries(sink);
}

Eigen::Matrix<double, 6, 1> collocationDynamics(const Vehicle& vehicle, const CollocationPoint& z) {
  Vec6 F;
  Mat69 J;
  dynamicsWithJacobian(vehicle, z, F, J);
  return F;
}

// ---- Ipopt ----

namespace {

const char* applicationStatusName(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "Unknown_Ipopt_Status";
}

class CollocationNlp : public Ipopt::TNLP {
 public:
  CollocationNlp(const CollocationTranscription& problem, std::vector<double> start,
                 std::function<void(int, double, double)> on_iteration)
      : problem_(problem),
        start_(std::move(start)),
        best_(start_),
        on_iteration_(std::move(on_iteration)) {}

  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iteration, Ipopt::Number objective,
                             Ipopt::Number primal_infeasibility, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    if (on_iteration_) on_iteration_(iteration, objective, primal_infeasibility);
    return true;
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = problem_.variables();
    m = problem_.constraints();
    nnz_jac_g = problem_.jacobianNonzeros();
    nnz_h_lag = problem_.hessianNonzeros();
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    problem_.bounds(x_l, x_u, g_l, g_u);
    return true;
  }
  bool get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling, Ipopt::Index,
                              Ipopt::Number* x_scaling, bool& use_g_scaling, Ipopt::Index,
                              Ipopt::Number* g_scaling) override {
    obj_scaling = 1.0;
    use_x_scaling = use_g_scaling = true;
    problem_.scaling(x_scaling, g_scaling);
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number*, Ipopt::Number*, Ipopt::Index, bool init_lambda,
                          Ipopt::Number*) override {
    if (init_z || init_lambda) return false;
    if (init_x) std::copy(start_.begin(), start_.begin() + n, x);
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = problem_.objective(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    problem_.objectiveGradient(x, g);
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index m,
              Ipopt::Number* g) override {
    problem_.constraintValues(x, g);
    for (Ipopt::Index i = 0; i < m; ++i)
      if (!std::isfinite(g[i])) return false;
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr)
      problem_.jacobianStructure(rows, cols);
    else
      problem_.jacobianValues(x, values);
    return true;
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* rows,
              Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr)
      problem_.hessianStructure(rows, cols);
    else
      problem_.hessianValues(x, obj_factor, lambda, values);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number obj_value,
                         const Ipopt::IpoptData* data, Ipopt::IpoptCalculatedQuantities*) override {
    best_.assign(x, x + n);
    objective_ = obj_value;
    // Where the solve's time went: the primal-dual system solves (factorisations, inertia
    // corrections, back-solves) are the linear solver's. TimingStats() is a non-const accessor.
    if (data != nullptr)
      linear_system_time_ = const_cast<Ipopt::IpoptData*>(data)
                                ->TimingStats()
                                .PDSystemSolverTotal()
                                .TotalWallclockTime();
  }

  const std::vector<double>& solution() const { return best_; }
  double objectiveValue() const { return objective_; }
  double linearSystemTime() const { return linear_system_time_; }

 private:
  const CollocationTranscription& problem_;
  std::vector<double> start_;
  std::vector<double> best_;
  double objective_ = 0;
  double linear_system_time_ = 0;
  std::function<void(int, double, double)> on_iteration_;
};

}  // namespace

CollocationSolution solveCollocation(const Map& map, const CollocationSetup& setup,
                                     const CollocationGuess& guess, const IpoptSettings& ipopt) {
  const CollocationTranscription problem(map, setup);
  Ipopt::SmartPtr<CollocationNlp> nlp =
      new CollocationNlp(problem, problem.pack(guess), ipopt.on_iteration);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& options = *app->Options();
  options.SetIntegerValue("print_level", ipopt.verbose ? 5 : 0);
  options.SetStringValue("sb", "yes");
  options.SetNumericValue("tol", ipopt.tolerance);
  options.SetNumericValue("constr_viol_tol", ipopt.constraint_tolerance);
  options.SetNumericValue("acceptable_tol", 1e-6);
  options.SetNumericValue("acceptable_constr_viol_tol", 1e-6);
  options.SetStringValue("mu_strategy", "adaptive");
  options.SetIntegerValue("max_iter", ipopt.max_iterations);
  options.SetNumericValue("max_cpu_time", ipopt.max_cpu_time);
  if (ipopt.linear_solver == LinearSolverKind::Ldlt) {
    // Our LDLᵀ behind the MA27 hook (kkt_factorization.hpp says why these options).
    kkt::registerKktFactorization();
    kkt::KktOptions kkt_options;
    kkt_options.static_regularisation = ipopt.ldlt_static_regularisation;
    kkt_options.skip_doomed_trial = ipopt.ldlt_skip_doomed_trial;
    kkt::setKktOptionsForThisThread(kkt_options);
    options.SetStringValue("linear_solver", "ma27");
    options.SetStringValue("linear_system_scaling", "none");
    options.SetNumericValue("ma27_pivtol", 1e-8);
    options.SetNumericValue("ma27_pivtolmax", 1e-8);
  } else {
    options.SetStringValue("linear_solver", "mumps");
    // One fixed ordering (AMF): MUMPS's automatic choice switched between AMF and METIS from
    // run to run, and the path of a nonconvex solve depends on the last bits (same seed, same
    // result).
    options.SetIntegerValue("mumps_pivot_order", 2);
  }
  if (ipopt.user_scaling) options.SetStringValue("nlp_scaling_method", "user-scaling");
  options.SetStringValue("hessian_approximation", ipopt.exact_hessian ? "exact" : "limited-memory");
  if (ipopt.finite_difference_jacobian)
    options.SetStringValue("jacobian_approximation", "finite-difference-values");
  if (!ipopt.derivative_test.empty()) {
    options.SetStringValue("derivative_test", ipopt.derivative_test);
    options.SetNumericValue("derivative_test_tol", ipopt.derivative_test_tolerance);
    options.SetNumericValue("derivative_test_perturbation", 1e-7);
  }
  if (!ipopt.output_file.empty()) {
    options.SetStringValue("output_file", ipopt.output_file);
    options.SetIntegerValue("file_print_level", 5);
  }

  CollocationSolution solution;
  solution.variables = problem.variables();
  solution.constraints = problem.constraints();
  solution.jacobian_nonzeros = problem.jacobianNonzeros();
  solution.hessian_nonzeros = problem.hessianNonzeros();
  // Options come only from here and `ipopt.options` (never from an ipopt.opt in the working
  // directory, which Initialize() would read).
  std::istringstream options_text(ipopt.options);
  Ipopt::ApplicationReturnStatus status = app->Initialize(options_text);
  if (status != Ipopt::Solve_Succeeded) {
    solution.status = applicationStatusName(status);
    return solution;
  }
  kkt::resetKktStatistics();  // per thread: Ipopt runs the factorisation in this one
  const auto start = std::chrono::steady_clock::now();
  status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  solution.solve_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  solution.status = applicationStatusName(status);
  solution.solved = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  if (Ipopt::IsValid(app->Statistics())) solution.iterations = app->Statistics()->IterationCount();
  problem.unpack(nlp->solution().data(), solution);
  solution.objective = nlp->objectiveValue();
  solution.linear_system_time = nlp->linearSystemTime();
  if (ipopt.linear_solver == LinearSolverKind::Ldlt) {
    const kkt::KktStatistics counts = kkt::kktStatistics();
    solution.factorizations = counts.factorizations;
    solution.skipped_factorizations = counts.skipped;
    if (counts.breakdowns > 0) solution.linear_solver_error = kkt::lastKktBreakdown();
  }
  return solution;
}

}  // namespace omniplan
