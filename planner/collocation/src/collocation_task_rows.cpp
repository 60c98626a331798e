#include "collocation_task_rows.hpp"

#include "collocation_problem_impl.hpp"
#include "omniplan/dynamics/error.hpp"

namespace omniplan {

CollocationTaskRows::CollocationTaskRows(const Map& map, double clearance_margin, int points,
                                         const std::vector<int>& point_segments)
    : vehicle_(map.vehicle),
      active_(!isSingleMove(map) || map.grid),
      max_speed_(map.limits.motion.max_speed.value_or(0)),
      max_acceleration_(map.limits.motion.max_acceleration.value_or(0)),
      max_yaw_acceleration_(map.limits.motion.max_yaw_acceleration.value_or(0)),
      clearance_margin_(clearance_margin),
      point_segments_(point_segments),
      grid_(map.grid ? map.grid->field : nullptr),
      footprint_radius_(map.vehicle->params().footprint_radius) {
  if (grid_) pose_curvature_ = true;  // the field's x–y Hessian
  if (!point_segments_.empty() && static_cast<int>(point_segments_.size()) != points)
    throw InputError("refinement.point_segments", "needs one segment per point (2K+1)");
  for (std::size_t s = 0; s < segmentCount(map); ++s) {
    headings_.push_back(segmentHeading(map, s));
    keep_in_.emplace_back(map.vehicle->params().footprint_radius, segmentKeepIn(map, s));
    if (headings_.back().kind == HeadingRuleKind::kPointAt) pose_curvature_ = true;
  }
  for (int s : point_segments_)
    if (s < 0 || s >= static_cast<int>(segmentCount(map)))
      throw InputError("refinement.point_segments", "segment index out of range");
}

int CollocationTaskRows::rowCount(int p) const {
  if (!active_) return 0;
  const int s = segmentOf(p);
  return (max_speed_ > 0 ? 1 : 0) + (max_acceleration_ > 0 ? 1 : 0) +
         (max_yaw_acceleration_ > 0 ? 1 : 0) + headingRowCount(headings_[s]) +
         (p > 0 ? keep_in_[s].rowCount() + (grid_ ? 1 : 0) : 0);
}

CollocationTaskRows::Row CollocationTaskRows::row(int p, int r, const CollocationPoint& z) const {
  const int s = segmentOf(p);
  const Vec3 pose = z.head<3>(), v = z.segment<3>(kV);
  Row out;
  auto add = [&out](int column, double d) {
    out.columns[out.count] = column;
    out.gradient[out.count++] = d;
  };
  if (max_speed_ > 0) {
    if (r == 0) {
      // The speed of S: (max² − v1² − v2²)/(2 max) ≥ 0.
      const LimitMargin m =
          motionLimitMargin(*vehicle_, MotionLimitKind::kSpeed, max_speed_, v, Vec3::Zero());
      out.value = m.value;
      add(kV, m.d_v(0));
      add(kV + 1, m.d_v(1));
      return out;
    }
    --r;
  }
  // The acceleration caps at v̇(v, U): (max² − q²)/(2 max) ≥ 0 on the (v, U) columns.
  for (const auto& [kind, max] :
       {std::make_pair(MotionLimitKind::kAcceleration, max_acceleration_),
        std::make_pair(MotionLimitKind::kYawAcceleration, max_yaw_acceleration_)}) {
    if (!(max > 0)) continue;
    if (r == 0) {
      const LimitMargin m = motionLimitMargin(*vehicle_, kind, max, v, z.segment<3>(kU));
      out.value = m.value;
      for (int i = 0; i < 3; ++i) add(kV + i, m.d_v(i));
      for (int i = 0; i < 3; ++i) add(kU + i, m.d_U(i));
      return out;
    }
    --r;
  }
  const HeadingRule& rule = headings_[s];
  if (r < headingRowCount(rule)) {
    const HeadingRowValue h = headingRow(rule, r, pose, v);
    out.value = h.value;
    switch (rule.kind) {
      case HeadingRuleKind::kFixed:
        add(kTheta, h.d_pose(2));
        break;
      case HeadingRuleKind::kPointAt:
        add(kX, h.d_pose(0));
        add(kY, h.d_pose(1));
        add(kTheta, h.d_pose(2));
        break;
      case HeadingRuleKind::kTangent:
        add(kV, h.d_v(0));
        add(kV + 1, h.d_v(1));
        break;
      case HeadingRuleKind::kFree:
        break;
    }
    return out;
  }
  r -= headingRowCount(rule);
  if (grid_ && r == keep_in_[s].rowCount()) {
    // The grid's blocked cells: S(p) − footprint − margin ≥ 0, S ≤ the true distance.
    const FieldValue f = grid_->value(z.head<2>());
    out.value = f.value - footprint_radius_ - clearance_margin_;
    add(kX, f.gradient(0));
    add(kY, f.gradient(1));
    return out;
  }
  const ClearanceValue e = keep_in_[s].row(r, z.head<2>());
  out.value = e.value - clearance_margin_;
  add(kX, e.gradient(0));
  add(kY, e.gradient(1));
  return out;
}

void CollocationTaskRows::addHessian(int p, const CollocationPoint& z, const double* l,
                                     Mat9& H) const {
  if (!active_) return;
  if (max_speed_ > 0) {
    H(kV, kV) -= *l / max_speed_;
    H(kV + 1, kV + 1) -= *l / max_speed_;
    ++l;
  }
  for (const auto& [kind, max] :
       {std::make_pair(MotionLimitKind::kAcceleration, max_acceleration_),
        std::make_pair(MotionLimitKind::kYawAcceleration, max_yaw_acceleration_)}) {
    if (!(max > 0)) continue;
    H.block<6, 6>(kV, kV) +=
        *l * motionLimitHessian(*vehicle_, kind, max, z.segment<3>(kV), z.segment<3>(kU));
    ++l;
  }
  const HeadingRule& rule = headings_[segmentOf(p)];
  for (int r = 0; r < headingRowCount(rule); ++r, ++l)
    H.topLeftCorner<3, 3>() += *l * headingRowHessian(rule, r, z.head<3>());
  // Keep-in edges are linear; the grid row comes after them (points p ≥ 1).
  if (grid_ && p > 0) {
    l += keep_in_[segmentOf(p)].rowCount();
    H.topLeftCorner<2, 2>() += *l * grid_->value(z.head<2>()).hessian;
  }
}

}  // namespace omniplan
