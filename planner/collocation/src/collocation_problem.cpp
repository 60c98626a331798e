// The separated Hermite–Simpson transcription of the minimum-time problem: its layout (which
// rows each point gets), bounds, scaling, the guess packed into variables, and the objective.
// Constraint rows: collocation_problem_rows.cpp; Hessian: collocation_problem_hessian.cpp; the
// Ipopt TNLP: ipopt_adapter.cpp.
#include <algorithm>
#include <cmath>

#include "collocation_problem_impl.hpp"
#include "omniplan/constraints/clearance.hpp"
#include "omniplan/dynamics/error.hpp"

namespace omniplan {

namespace {

// Convex vertices (counterclockwise) of a box.
std::vector<Vector2d> boxVertices(const BoxObstacle& box) {
  return {box.min, Vector2d(box.max(0), box.min(1)), box.max, Vector2d(box.min(0), box.max(1))};
}

// Bad setups as InputError naming the field.
void checkSetup(const Map& map, const CollocationSetup& setup) {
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
  if (!(map.limits.voltage > 0)) throw InputError("map.limits.voltage", "must be > 0");
  const std::size_t points = 2 * setup.interval_fractions.size() + 1;
  if (!setup.clearance_obstacles.empty() && setup.clearance_obstacles.size() != points)
    throw InputError("refinement.clearance_obstacles", "needs one list per point (2K+1)");
  const std::vector<int>& segments = setup.interval_segments;
  if (segments.empty()) {
    if (!setup.waypoints.empty())
      throw InputError("refinement.waypoints", "need interval_segments (one per interval)");
    return;
  }
  if (segments.size() != setup.interval_fractions.size())
    throw InputError("refinement.interval_segments", "needs one segment per interval (K)");
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const int before = k == 0 ? 0 : segments[k - 1];
    if (segments[k] != before && segments[k] != before + 1)
      throw InputError("refinement.interval_segments", "must run 0, 1, … in steps of one");
  }
  if (static_cast<std::size_t>(segments.back()) != setup.waypoints.size())
    throw InputError("refinement.waypoints", "need one per segment junction");
  for (const CollocationSetup::WaypointKnot& w : setup.waypoints)
    if (!(w.position_tolerance > 0) || (w.fix_theta && !(w.theta_tolerance >= 0)))
      throw InputError("refinement.waypoints", "tolerances must be > 0");
}

// Each interval's segment and fraction of it, and each waypoint's knot.
void layOutSegments(CollocationTranscription::Impl& d) {
  const std::vector<double>& fractions = d.setup.interval_fractions;
  d.interval_segment = d.setup.interval_segments;
  if (d.interval_segment.empty()) d.interval_segment.assign(d.K, 0);
  d.S = d.interval_segment.back() + 1;
  if (d.S == 1) {
    d.interval_tau = fractions;  // exactly as before segments existed
    return;
  }
  std::vector<double> share(d.S, 0.0);
  for (int k = 0; k < d.K; ++k) share[d.interval_segment[k]] += fractions[k];
  d.interval_tau.resize(d.K);
  for (int k = 0; k < d.K; ++k) {
    d.interval_tau[k] = fractions[k] / share[d.interval_segment[k]];
    if (d.isWaypointKnot(k)) d.waypoint_knot.push_back(k);
  }
}

// Which clearance rows each point gets, and where each point's path rows start.
void layOutPathRows(CollocationTranscription::Impl& d) {
  const int C = static_cast<int>(d.circles.size());
  d.point_circles.assign(d.P, {});
  d.point_hulls.assign(d.P, {});
  d.angle_used.assign((d.P - 1) * d.Q, 0);
  d.row_start.assign(d.P + 1, 0);
  d.row_start[0] = d.interval_rows * d.K;
  for (int p = 0; p < d.P; ++p) {
    int rows = d.reaction_rows + d.friction_rows + d.robust_rows + d.tasks.rowCount(p);
    if (p > 0) {
      std::vector<int> all(C + d.Q);
      for (int o = 0; o < C + d.Q; ++o) all[o] = o;
      const std::vector<int>& ids =
          d.setup.clearance_obstacles.empty() ? all : d.setup.clearance_obstacles[p];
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
}

}  // namespace

std::vector<int> pointSegmentsOf(const std::vector<int>& interval_segments) {
  std::vector<int> points(2 * interval_segments.size() + 1, 0);
  for (std::size_t k = 0; k < interval_segments.size(); ++k)
    points[2 * k + 1] = points[2 * k + 2] = interval_segments[k];
  return points;
}

CollocationTranscription::CollocationTranscription(const Map& map, const CollocationSetup& setup)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  checkSetup(map, setup);
  d.vehicle = map.vehicle;
  d.setup = setup;
  if (d.setup.point_segments.empty() && !setup.interval_segments.empty())
    d.setup.point_segments = pointSegmentsOf(setup.interval_segments);
  d.bounds_min = map.bounds_min;
  d.bounds_max = map.bounds_max;
  d.start = map.start;
  d.goal = Vector2d(map.goal.x, map.goal.y);
  d.goal_stop = map.goal.stop;
  d.voltage_limit = map.limits.voltage;
  d.reaction_floor = map.limits.reaction_margin + setup.reaction_margin_extra;
  d.friction = map.limits.friction.has_value();
  d.mu = d.friction ? *map.limits.friction : 0.0;
  // A robust map's clearance reserve keeps room for the closed loop's tracking error.
  const double clearance_margin =
      setup.clearance_margin + (map.uncertainty.empty() ? 0.0 : map.uncertainty.clearance_reserve);
  d.keep_out = map.vehicle->params().footprint_radius + clearance_margin;
  d.circles = map.circles;
  for (const BoxObstacle& box : map.boxes) d.hulls.push_back(boxVertices(box));
  for (const PolygonObstacle& polygon : map.polygons) d.hulls.push_back(polygon.vertices);
  d.ball_scale = map.vehicle->staticReactions().cwiseMax(1.0);
  d.tasks = CollocationTaskRows(map, clearance_margin,
                                2 * static_cast<int>(setup.interval_fractions.size()) + 1,
                                d.setup.point_segments);
  if (map.limits.motion.max_yaw_rate)
    d.yaw_rate_bound = map.vehicle->lambda() * *map.limits.motion.max_yaw_rate;

  d.K = static_cast<int>(setup.interval_fractions.size());
  d.P = 2 * d.K + 1;
  layOutSegments(d);
  d.Q = static_cast<int>(d.hulls.size());
  d.reaction_rows = setup.condition == ReactionConstraintKind::Exact ? 3 : 6;
  d.friction_rows = d.friction ? 6 : 0;
  if (!map.uncertainty.empty()) {
    // With μ, the no-slip rows of every vehicle of the box too (docs/robust.md §3.1); the
    // block's closed-loop reserves tighten these rows only (§5).
    const ParameterUncertainty& u = map.uncertainty;
    d.robust.emplace(*map.vehicle, u, d.reaction_floor + u.reaction_reserve, d.voltage_limit,
                     voltageReserve(u, d.voltage_limit), d.friction ? d.mu - u.friction_reserve : 0,
                     setup.friction_margin_extra);
    d.robust_rows = d.robust->rows();
  }
  layOutPathRows(d);
  d.n = d.durationIndex() + 1 + (d.P - 1) * d.Q + (d.S - 1);
  d.goal_row = d.row_start[d.P];
  if (setup.tangent_circle_radius > 0) {
    d.circle_first_point = 2;
    d.circle_last_point = d.goal_stop ? d.P - 3 : d.P - 1;  // knots where v is not fixed
  }
  const int circle_knots = d.circle_last_point >= d.circle_first_point
                               ? (d.circle_last_point - d.circle_first_point) / 2 + 1
                               : 0;
  d.waypoint_row = d.goal_row + 1 + 2 * circle_knots;
  d.m = d.waypoint_row + (d.S - 1);

  d.F.resize(d.P);
  d.J.resize(d.P);
  d.H.assign(d.P, Mat9::Zero());
  d.duration_cross.assign(d.P, CollocationPoint::Zero());
  d.duration_cross_next.assign(d.P, CollocationPoint::Zero());
  d.angle_block.assign((d.P - 1) * d.Q, Vec3::Zero());
  d.rate_cross.assign(d.K, 0.0);

  d.jac_nonzeros = d.countJacobianNonzeros();
  d.hess_nonzeros = d.countHessianNonzeros();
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
int CollocationTranscription::durationIndex() const {
  return impl_->durationIndex();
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
    if (d.robust) {  // robust reaction and no-slip rows in newtons, voltage rows in volts
      const int first = row + d.reaction_rows + d.friction_rows;
      for (int r = 0; r < d.robust_rows; ++r)
        g_scaling[first + r] = d.robust->isForceRow(r) ? 1.0 / load : 1.0 / d.voltage_limit;
    }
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
    if (d.yaw_rate_bound > 0) {  // max_yaw_rate: |θ̇| = |v3|/Λ
      lo[kV + 2] = -d.yaw_rate_bound;
      hi[kV + 2] = d.yaw_rate_bound;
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
  // Waypoint knots: the heading within its tolerance, at rest where `stop`.
  for (int w = 0; w < d.S - 1; ++w) {
    const CollocationSetup::WaypointKnot& waypoint = d.setup.waypoints[w];
    const int knot = d.knotIndex(d.waypoint_knot[w]);
    if (waypoint.fix_theta) {
      xl[knot + kTheta] = waypoint.theta - waypoint.theta_tolerance;
      xu[knot + kTheta] = waypoint.theta + waypoint.theta_tolerance;
    }
    if (waypoint.stop)
      for (int k = kV; k < kU; ++k) xl[knot + k] = xu[knot + k] = 0.0;
  }
  for (int s = 0; s < d.S; ++s) {
    xl[d.segmentDurationIndex(s)] = d.setup.min_duration;
    xu[d.segmentDurationIndex(s)] = d.setup.max_duration;
  }
  for (int i = d.durationIndex() + 1; i < d.durationIndex() + 1 + (d.P - 1) * d.Q; ++i) {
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
  for (int r = d.goal_row + 1; r < d.waypoint_row; ++r) gl[r] = gu[r] = 0.0;
  for (int r = d.waypoint_row; r < d.m; ++r) {  // waypoint disks, ≤ 0 as the goal's
    gl[r] = -kInfinity;
    gu[r] = 0.0;
  }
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
  if (d.S == 1) {
    x[d.durationIndex()] = guess.duration;
  } else {  // T_s: the guess's time over segment s
    for (int k = 0; k < d.K; ++k)
      x[d.intervalDurationIndex(k)] += d.setup.interval_fractions[k] * guess.duration;
  }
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
  solution.separation_angles.assign(x + d.durationIndex() + 1,
                                    x + d.durationIndex() + 1 + (d.P - 1) * d.Q);
  solution.segment_durations.resize(d.S);
  for (int s = 0; s < d.S; ++s) solution.segment_durations[s] = x[d.segmentDurationIndex(s)];
  if (d.S == 1) {
    solution.duration = x[d.durationIndex()];
    solution.interval_fractions = d.setup.interval_fractions;
    return;
  }
  solution.duration = 0;
  for (double T : solution.segment_durations) solution.duration += T;
  solution.interval_fractions.resize(d.K);
  for (int k = 0; k < d.K; ++k)
    solution.interval_fractions[k] =
        d.interval_tau[k] * x[d.intervalDurationIndex(k)] / solution.duration;
}

double CollocationTranscription::objective(const double* x) const {
  const Impl& d = *impl_;
  double rate = 0;
  for (int k = 0; k < d.K; ++k) {
    const Vec3 dU = Eigen::Map<const Vec3>(x + d.knotIndex(k + 1) + kU) -
                    Eigen::Map<const Vec3>(x + d.knotIndex(k) + kU);
    rate += dU.squaredNorm() / d.setup.interval_fractions[k];
  }
  double duration = x[d.durationIndex()];  // Σ_s T_s
  for (int s = 1; s < d.S; ++s) duration += x[d.segmentDurationIndex(s)];
  return duration + d.setup.control_rate_weight * rate / (d.voltage_limit * d.voltage_limit);
}

void CollocationTranscription::objectiveGradient(const double* x, double* gradient) const {
  const Impl& d = *impl_;
  std::fill(gradient, gradient + d.n, 0.0);
  for (int s = 0; s < d.S; ++s) gradient[d.segmentDurationIndex(s)] = 1.0;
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

}  // namespace omniplan
