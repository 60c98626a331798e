#pragma once
// The task rows of the transcription (docs/planning.md §4): at every point the motion limits
// (max_speed, max_acceleration and max_yaw_acceleration as rows, the last two from v̇(v, U);
// max_yaw_rate is a bound on v3, see bounds()), the segment's heading rule and, at points p ≥ 1,
// its keep-in edges and the occupancy grid's distance field (S − footprint − margin, docs/grids.md
// §5), all ≥ 0 where they hold, from the one copy in constraints/ (motion_limits, heading_rule,
// keep_in, distance_field). A map that is a single move has none, and its transcription is the same
// as before these rows existed. Private to the stage.
#include <memory>
#include <vector>

#include "collocation_problem.hpp"
#include "omniplan/constraints/heading_rule.hpp"
#include "omniplan/constraints/keep_in.hpp"
#include "omniplan/constraints/motion_limits.hpp"

namespace omniplan {

class CollocationTaskRows {
 public:
  CollocationTaskRows() = default;
  // `point_segments`: the segment of each point (empty: all in segment 0).
  CollocationTaskRows(const Map& map, double clearance_margin, int points,
                      const std::vector<int>& point_segments);
  bool active() const { return active_; }
  bool hasPoseCurvature() const { return pose_curvature_; }  // point_at: x–y–θ Hessian terms
  // Acceleration caps: v–U and U–U Hessian terms (off the diagonal).
  bool hasVoltageCurvature() const { return max_acceleration_ > 0 || max_yaw_acceleration_ > 0; }
  int rowCount(int p) const;
  // Row r of point p at z: value, and ∂/∂z on the columns `columns[0..count)` (indices into z).
  struct Row {
    double value = 0;
    int count = 0;
    int columns[6] = {0, 0, 0, 0, 0, 0};
    double gradient[6] = {0, 0, 0, 0, 0, 0};
  };
  Row row(int p, int r, const CollocationPoint& z) const;
  // Σ_r λ_r ∇²row_r into point p's 9×9 block (the speed row's v–v, the acceleration rows' (v, U)
  // block, the heading rule's pose block).
  void addHessian(int p, const CollocationPoint& z, const double* multipliers,
                  Eigen::Matrix<double, 9, 9>& H) const;

 private:
  int segmentOf(int p) const { return point_segments_.empty() ? 0 : point_segments_[p]; }
  std::shared_ptr<const Vehicle> vehicle_;
  bool active_ = false, pose_curvature_ = false;
  double max_speed_ = 0;             // 0: no speed row
  double max_acceleration_ = 0;      // 0: no acceleration-of-S row
  double max_yaw_acceleration_ = 0;  // 0: no yaw-acceleration row
  double clearance_margin_ = 0;
  std::vector<HeadingRule> headings_;     // per segment
  std::vector<KeepInCondition> keep_in_;  // per segment
  std::vector<int> point_segments_;
  std::shared_ptr<const DistanceField> grid_;  // null: no grid row
  double footprint_radius_ = 0;                // [m]
};

}  // namespace omniplan
