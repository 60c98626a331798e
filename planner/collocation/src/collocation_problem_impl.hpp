#pragma once
// The transcription's layout (variable and row indices, per-point scratch) shared by
// collocation_problem.cpp (construction, bounds, objective), collocation_problem_rows.cpp
// (constraint values, Jacobian and its sparsity) and collocation_problem_hessian.cpp (Lagrangian
// Hessian). Private to the stage.
#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <optional>
#include <vector>

#include "collocation_problem.hpp"
#include "collocation_task_rows.hpp"
#include "omniplan/constraints/robust_conditions.hpp"

namespace omniplan {
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat69 = Eigen::Matrix<double, 6, 9>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Eigen::Vector2d;

constexpr double kInfinity = 1e19;  // Ipopt's default nlp_{lower,upper}_bound_inf
constexpr int kPointSize = 9;

// Index of each variable inside z = (x, y, θ, v1, v2, v3, U1, U2, U3).
enum : int { kX = 0, kY = 1, kTheta = 2, kV = 3, kU = 6 };

// Hermite–Simpson weights per point of an interval (knot k, midpoint, knot k+1):
// Simpson: z_{k+1} − z_k − (h/6)(F_k + 4F_m + F_{k+1}) = 0
// Hermite: z_m − (z_k + z_{k+1})/2 − (h/8)(F_k − F_{k+1}) = 0, with h = τ_k T.
constexpr double kSimpsonIdentity[3] = {-1.0, 0.0, 1.0};
constexpr double kSimpsonRate[3] = {-1.0 / 6.0, -4.0 / 6.0, -1.0 / 6.0};
constexpr double kHermiteIdentity[3] = {-0.5, 1.0, -0.5};
constexpr double kHermiteRate[3] = {-1.0 / 8.0, 0.0, 1.0 / 8.0};

// F(z) = (ẋ, ẏ, θ̇, v̇) with ∂F/∂z.
void dynamicsWithJacobian(const Vehicle& vehicle, const CollocationPoint& z, Vec6& F, Mat69& J);

// Sinks of the row traversal (value(row, g), add(row, col, ∂g/∂x)) and of the Hessian entries
// (add(row, col, h)): count, structure, or values in traversal order.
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
struct EntryValueSink {
  double* values;
  int n = 0;
  void value(int, double) {}
  void add(int, int, double v) { values[n++] = v; }
};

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
  CollocationTaskRows tasks;                 // limits, heading rules, keep-in (none: single move)
  double yaw_rate_bound = 0;                 // Λ max_yaw_rate on |v3| (0: none)
  // The map's uncertainty box (docs/robust.md): its rows follow the no-slip rows at every point.
  std::optional<RobustConditions> robust;

  int K = 0, P = 0, Q = 0;  // intervals, points, hulls
  int interval_rows = 12;   // 6 Simpson, 6 Hermite
  int reaction_rows = 3, friction_rows = 0, robust_rows = 0;
  int n = 0, m = 0, jac_nonzeros = 0, hess_nonzeros = 0;
  int goal_row = 0;
  // Segments (CollocationSetup::interval_segments): S durations, per interval its segment and
  // τ_k within it (the setup's fraction with one segment), per waypoint its knot, and the first
  // waypoint row (the last rows).
  int S = 1;
  std::vector<int> interval_segment;
  std::vector<double> interval_tau;
  std::vector<int> waypoint_knot;
  int waypoint_row = 0;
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
  // At a waypoint knot, ∂²L/∂T_{s+1}∂z_p of the interval after it (duration_cross: T_s's).
  mutable std::vector<Eigen::Matrix<double, 9, 1>> duration_cross_next;
  mutable std::vector<Vec3> angle_block;  // per (p ≥ 1, q): (∂²/∂φ², ∂²/∂φ∂x, ∂²/∂φ∂y)
  mutable std::vector<double> rate_cross;  // per interval: ∂²L/∂U_{k+1,i}∂U_{k,i} (same for i)

  // Knots carry (x, y, θ, v, U), 9 variables; midpoints only their state (6): their voltages are
  // the mean of the two knots', so the voltages are linear on each interval, as replayed.
  static constexpr int kIntervalSize = kPointSize + 6;
  int pointIndex(int p) const { return kIntervalSize * (p / 2) + (p % 2 ? kPointSize : 0); }
  int knotIndex(int k) const { return kIntervalSize * k; }
  int durationIndex() const { return kIntervalSize * K + kPointSize; }
  int angleIndex(int p, int q) const { return durationIndex() + 1 + (p - 1) * Q + q; }
  // T_s: T_0 where T always was, the others after the angles.
  int segmentDurationIndex(int s) const {
    return s == 0 ? durationIndex() : durationIndex() + (P - 1) * Q + s;
  }
  int intervalDurationIndex(int k) const { return segmentDurationIndex(interval_segment[k]); }
  // Point p's segment: its interval's (a knot: the interval ending there; knot 0: the first).
  int point_segment(int p) const {
    return interval_segment[p % 2 ? p / 2 : std::max(p / 2 - 1, 0)];
  }
  // Knot index k of a waypoint (a segment starts there), for 0 < k < K.
  bool isWaypointKnot(int k) const {
    return k > 0 && k < K && interval_segment[k] != interval_segment[k - 1];
  }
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

  // Defined in collocation_problem_rows.cpp and collocation_problem_hessian.cpp.
  template <class Sink>
  void rows(const double* x, Sink& out) const;
  template <class Sink>
  void defectRows(const double* x, int k, Sink& out) const;
  template <class Sink>
  void wheelRows(const CollocationPoint& z, int p, int& row, Sink& out) const;
  template <class Sink>
  void robustRows(const CollocationPoint& z, int p, int& row, Sink& out) const;
  template <class Sink>
  void clearanceRows(const double* x, const CollocationPoint& z, int p, int& row, Sink& out) const;
  template <class Sink>
  void goalRows(const double* x, Sink& out) const;
  template <class Sink>
  void taskRows(const CollocationPoint& z, int p, Sink& out) const;
  int countJacobianNonzeros() const;
  template <class Sink>
  void hessianEntries(Sink& out) const;
  int countHessianNonzeros() const;
  void accumulateHessian(const double* x, double sigma, const double* lambda) const;
  void addDefectHessian(const double* x, const double* lambda) const;
  const double* addWheelHessian(int p, const Vec3& v, const double* l) const;
  const double* addRobustHessian(int p, const CollocationPoint& z, const double* l) const;
  template <class Sink>
  void robustHessianEntries(Sink& out) const;
  void addClearanceHessian(const double* x, const CollocationPoint& z, int p,
                           const double* l) const;
};

}  // namespace omniplan
