#pragma once
// Heading rules (docs/formats.md §2): free, fixed θ*, tangent (along the velocity of S) and
// point_at a target, each within a tolerance r. Allocation-free, for every stage.
//
// Two forms. The angular error (radians; verification's margin is r − error) and smooth rows,
// ≥ 0 where the rule holds, for the optimiser and the search:
//   fixed     cos(θ − θ*) − cos r                       (wrap-free)
//   point_at  cos(θ − φ) − cos r, φ = atan2(t − S)       (t: the target)
//   tangent   v1 sin r ∓ v2 cos r (two rows; body-frame velocity of S in the cone |angle| ≤ r)
// The tangent rows hold at rest, and imply the angular error ≤ r at every speed; verification
// checks the angle only above kTangentMinSpeed, where the heading of the velocity is meaningful.
#include <Eigen/Core>

#include "omniplan/dynamics/types.hpp"

namespace omniplan {

enum class HeadingRuleKind { kFree, kFixed, kTangent, kPointAt };

struct HeadingRule {
  HeadingRuleKind kind = HeadingRuleKind::kFree;
  double theta = 0;                                  // θ* [rad], fixed
  Eigen::Vector2d target = Eigen::Vector2d::Zero();  // t [m], point_at
  double tolerance = 0;                              // r [rad], 0 < r (tangent: r < π/2)
};

// Below this speed of S the tangent rule is not checked by verification [m/s].
inline constexpr double kTangentMinSpeed = 0.05;

const char* headingRuleName(HeadingRuleKind kind);  // "free", "fixed", "tangent", "point_at"

// The heading the rule asks for at pose (x, y, θ) and pseudovelocities v; false when there is
// none (free; tangent below kTangentMinSpeed; point_at at the target itself).
bool wantedHeading(const HeadingRule& rule, const Vec3& pose, const Vec3& v, double& heading);
// |wrapped θ − wanted heading| in [0, π], 0 when there is no wanted heading.
double headingError(const HeadingRule& rule, const Vec3& pose, const Vec3& v);

// Number of smooth rows: 0 free, 1 fixed and point_at, 2 tangent.
int headingRowCount(const HeadingRule& rule);

// One smooth row with its gradient in pose (x, y, θ) and v.
struct HeadingRowValue {
  double value = 0;
  Vec3 d_pose = Vec3::Zero();
  Vec3 d_v = Vec3::Zero();
};
HeadingRowValue headingRow(const HeadingRule& rule, int row, const Vec3& pose, const Vec3& v);
// ∂²row/∂pose² (the rows are linear in v and do not couple pose and v).
Mat3 headingRowHessian(const HeadingRule& rule, int row, const Vec3& pose);
// The smallest row with its gradient (+∞ value for free), for a single validity check.
HeadingRowValue headingMargin(const HeadingRule& rule, const Vec3& pose, const Vec3& v);

}  // namespace omniplan
