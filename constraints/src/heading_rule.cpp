#include "omniplan/constraints/heading_rule.hpp"

#include <cmath>
#include <limits>

#include "omniplan/dynamics/angles.hpp"

namespace omniplan {

const char* headingRuleName(HeadingRuleKind kind) {
  switch (kind) {
    case HeadingRuleKind::kFree:
      return "free";
    case HeadingRuleKind::kFixed:
      return "fixed";
    case HeadingRuleKind::kTangent:
      return "tangent";
    case HeadingRuleKind::kPointAt:
      return "point_at";
  }
  return "";
}

bool wantedHeading(const HeadingRule& rule, const Vec3& pose, const Vec3& v, double& heading) {
  switch (rule.kind) {
    case HeadingRuleKind::kFree:
      return false;
    case HeadingRuleKind::kFixed:
      heading = rule.theta;
      return true;
    case HeadingRuleKind::kTangent: {
      if (std::hypot(v(0), v(1)) <= kTangentMinSpeed) return false;
      // The world-frame velocity's direction is θ + atan2(v2, v1).
      heading = pose(2) + std::atan2(v(1), v(0));
      return true;
    }
    case HeadingRuleKind::kPointAt: {
      const double dx = rule.target(0) - pose(0), dy = rule.target(1) - pose(1);
      if (dx == 0 && dy == 0) return false;
      heading = std::atan2(dy, dx);
      return true;
    }
  }
  return false;
}

double headingError(const HeadingRule& rule, const Vec3& pose, const Vec3& v) {
  double heading = 0;
  if (!wantedHeading(rule, pose, v, heading)) return 0;
  return angularDistance(pose(2), heading);
}

int headingRowCount(const HeadingRule& rule) {
  switch (rule.kind) {
    case HeadingRuleKind::kFree:
      return 0;
    case HeadingRuleKind::kTangent:
      return 2;
    default:
      return 1;
  }
}

namespace {

// Unit vector u = d/|d| from S to the target, |d|, and P = I − u uᵀ.
struct TargetDirection {
  Eigen::Vector2d u;
  double distance;
};
TargetDirection targetDirection(const HeadingRule& rule, const Vec3& pose) {
  const Eigen::Vector2d d(rule.target(0) - pose(0), rule.target(1) - pose(1));
  const double n = d.norm();
  // At the target itself any direction will do (the row is not differentiable there).
  return {n > 1e-12 ? Eigen::Vector2d(d / n) : Eigen::Vector2d::UnitX(), std::max(n, 1e-12)};
}

}  // namespace

HeadingRowValue headingRow(const HeadingRule& rule, int row, const Vec3& pose, const Vec3& v) {
  HeadingRowValue out;
  const double c = std::cos(pose(2)), s = std::sin(pose(2));
  switch (rule.kind) {
    case HeadingRuleKind::kFree:
      break;
    case HeadingRuleKind::kFixed: {
      out.value = std::cos(pose(2) - rule.theta) - std::cos(rule.tolerance);
      out.d_pose(2) = -std::sin(pose(2) - rule.theta);
      break;
    }
    case HeadingRuleKind::kTangent: {
      const double sign = row == 0 ? 1.0 : -1.0;
      const double sr = std::sin(rule.tolerance), cr = std::cos(rule.tolerance);
      out.value = v(0) * sr - sign * v(1) * cr;
      out.d_v = Vec3(sr, -sign * cr, 0);
      break;
    }
    case HeadingRuleKind::kPointAt: {
      // h·u − cos r with h = (cos θ, sin θ): the cosine of the angle between heading and target.
      const TargetDirection t = targetDirection(rule, pose);
      const Eigen::Vector2d h(c, s), h_prime(-s, c);
      const double a = h.dot(t.u);
      out.value = a - std::cos(rule.tolerance);
      // ∂(h·u)/∂d = P h / |d| and S = t − d.
      const Eigen::Vector2d d_d = (h - a * t.u) / t.distance;
      out.d_pose = Vec3(-d_d(0), -d_d(1), h_prime.dot(t.u));
      break;
    }
  }
  return out;
}

Mat3 headingRowHessian(const HeadingRule& rule, int /*row*/, const Vec3& pose) {
  Mat3 H = Mat3::Zero();
  const double c = std::cos(pose(2)), s = std::sin(pose(2));
  switch (rule.kind) {
    case HeadingRuleKind::kFixed:
      H(2, 2) = -std::cos(pose(2) - rule.theta);
      break;
    case HeadingRuleKind::kPointAt: {
      const TargetDirection t = targetDirection(rule, pose);
      const Eigen::Vector2d h(c, s), h_prime(-s, c);
      const double a = h.dot(t.u);
      const Eigen::Matrix2d P = Eigen::Matrix2d::Identity() - t.u * t.u.transpose();
      const Eigen::Vector2d Ph = P * h;
      // ∂²(h·u)/∂d² = −(Ph uᵀ + u (Ph)ᵀ + a P)/|d|², ∂²/∂d∂θ = P h'/|d|, ∂²/∂θ² = −a; S = t − d
      // flips the sign of the mixed term only.
      H.topLeftCorner<2, 2>() =
          -(Ph * t.u.transpose() + t.u * Ph.transpose() + a * P) / (t.distance * t.distance);
      const Eigen::Vector2d mixed = -(P * h_prime) / t.distance;
      H(0, 2) = H(2, 0) = mixed(0);
      H(1, 2) = H(2, 1) = mixed(1);
      H(2, 2) = -a;
      break;
    }
    default:
      break;
  }
  return H;
}

HeadingRowValue headingMargin(const HeadingRule& rule, const Vec3& pose, const Vec3& v) {
  HeadingRowValue best;
  best.value = std::numeric_limits<double>::infinity();
  for (int row = 0; row < headingRowCount(rule); ++row) {
    const HeadingRowValue r = headingRow(rule, row, pose, v);
    if (r.value < best.value) best = r;
  }
  return best;
}

}  // namespace omniplan
