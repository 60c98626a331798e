#pragma once
// The feedback law of a trajectory file on a robot (docs/feedback.md §7):
//   U = clamp(U_ff(t) + K(t) e, −U_max, U_max),  e = x_ref(t) − x_measured (θ wrapped),
// the same function the closed-loop verification runs (feedbackVoltage,
// omniplan/dynamics/closed_loop.hpp). Allocation-free; benchmarks/README.md gives the cost per
// call.
#include "omniplan/core/trajectory.hpp"
#include "omniplan/dynamics/closed_loop.hpp"

namespace omniplan {

struct TrackingCommand {
  Vec3 voltages = Vec3::Zero();     // U after the clamp [V]: what the motors get
  Vec3 feedforward = Vec3::Zero();  // U_ff(t) [V]
  Vec6 error = Vec6::Zero();        // e = x_ref − x_measured (m, m, rad, m/s, m/s, m/s)
  bool saturated = false;           // some |U_ff + K e| exceeded U_max and was clamped
};

class TrackingController {
 public:
  // InputError("trajectory.feedback", ...) when the file has no gains (only refined
  // trajectories written by `plan` have them). `period` [s]: how long the robot holds each
  // command (its loop's period); then U_ff is the mean of the file's over [t, t + period], so that
  // the held voltage gives the file's impulse. 0: U_ff(t), the closed-loop verification's law
  // to the bit. InputError::option("period", ...) unless 0 ≤ period.
  explicit TrackingController(const Trajectory& trajectory, double period = 0);

  // `measured`: (x, y, θ, v1, v2, v3) of the body point where the file's vehicle has its centre
  // of mass, v1, v2 in the platform frame and v3 = Λ θ̇ (docs/feedback.md §2). Time is the
  // trajectory's (t_0 at its start); held at the ends.
  TrackingCommand command(double t, const PlanarState& measured) const;
  Vec3 voltages(double t, const PlanarState& measured) const;

  double voltageLimit() const { return reference_.voltage_limit; }
  double period() const { return period_; }
  double startTime() const { return reference_.t.front(); }
  double endTime() const { return reference_.t.back(); }

 private:
  FeedbackReference reference_;
  double period_ = 0;
};

}  // namespace omniplan
