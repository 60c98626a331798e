#include "omniplan/core/tracking_controller.hpp"

#include <cmath>

#include "omniplan/core/closed_loop.hpp"
#include "omniplan/dynamics/error.hpp"

namespace omniplan {

TrackingController::TrackingController(const Trajectory& trajectory, double period)
    : reference_(feedbackReference(trajectory)), period_(period) {
  if (!(period >= 0) || !std::isfinite(period))
    throw InputError::option("period", "must be 0 or a positive number of seconds");
}

TrackingCommand TrackingController::command(double t, const PlanarState& measured) const {
  const ReferencePoint p = referenceAt(reference_, t);
  TrackingCommand out;
  out.feedforward = period_ > 0 ? averageControl(reference_, t, t + period_) : p.control;
  out.error = trackingError(p.state, measured);
  const Vec3 unclamped = out.feedforward + p.gain * out.error;
  const double limit = reference_.voltage_limit;
  out.voltages = unclamped.cwiseMax(-limit).cwiseMin(limit);
  out.saturated = (out.voltages.array() != unclamped.array()).any();
  return out;
}

Vec3 TrackingController::voltages(double t, const PlanarState& measured) const {
  return period_ > 0 ? command(t, measured).voltages : feedbackVoltage(reference_, t, measured);
}

}  // namespace omniplan
