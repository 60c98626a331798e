#pragma once
// A trajectory file at any time (docs/feedback.md §7): the reference a controller tracks and the
// quantities a robot's log or a motor driver wants, interpolated exactly as the dense
// verification and the closed loop read the file. Allocation-free per sample.
#include <vector>

#include "omniplan/core/trajectory.hpp"
#include "omniplan/dynamics/closed_loop.hpp"
#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

struct TrajectorySample {
  double t = 0;                              // s
  PlanarState state = PlanarState::Zero();   // (x, y, θ, v1, v2, v3): m, m, rad, m/s, m/s, m/s
  Vec3 control = Vec3::Zero();               // U_ff [V]
  FeedbackGain gain = FeedbackGain::Zero();  // K [V per unit of e]; zero without feedback
  Vec3 pose_rate = Vec3::Zero();             // (ẋ, ẏ, θ̇): m/s, m/s, rad/s
  Vec3 wheel_rates = Vec3::Zero();           // χ̇ = Σ v, relative to the platform [rad/s]
  Vec3 reactions = Vec3::Zero();             // N_i predicted at (v, U_ff) [N]
};

class TrajectorySampler {
 public:
  // InputError naming the field when the tables do not have one row per time, there are fewer
  // than 2 times, or the times do not increase.
  explicit TrajectorySampler(Trajectory trajectory);

  // At t, held at the ends outside [t_0, t_n]: the closed loop's reference (referenceAt,
  // omniplan/dynamics/closed_loop.hpp). The state is the cubic Hermite interpolant of the knots
  // and their rates f(x_k, U), θ the short way round; the gain and (linear files) U_ff are linear
  // between knots; a zero-order-hold file holds controls[k] on [t_k, t_{k+1}) as its replay does.
  // At a knot time every field is the knot's own value.
  TrajectorySample sample(double t) const;
  // t_0, t_0 + 1/rate, ... up to t_n, and t_n itself: InputError("rate", ...) unless
  // 0 < rate and the samples number at most 10^7.
  std::vector<TrajectorySample> samplesAtRate(double rate_hz) const;
  std::vector<TrajectorySample> samplesAtKnots() const;

  double startTime() const { return trajectory_.t.front(); }
  double endTime() const { return trajectory_.t.back(); }
  bool hasFeedback() const { return trajectory_.feedback.has_value(); }
  const Trajectory& trajectory() const { return trajectory_; }
  const Vehicle& vehicle() const { return vehicle_; }

 private:
  Trajectory trajectory_;
  Vehicle vehicle_;
  FeedbackReference reference_;  // the file's knots, rates and gains (zero without feedback)
};

}  // namespace omniplan
