#include "omniplan/dynamics/closed_loop.hpp"

#include <algorithm>
#include <cmath>

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"

namespace omniplan {

void validate(const FeedbackReference& r) {
  const std::size_t n = r.t.size();
  if (n < 2) throw InputError("feedback", "needs at least 2 knots");
  if (r.states.size() != n || r.controls.size() != n || r.gains.size() != n)
    throw InputError("feedback.gains", "must have one row per time (" + std::to_string(n) +
                                           "), has " + std::to_string(r.gains.size()));
  for (std::size_t k = 1; k < n; ++k)
    if (!(r.t[k] > r.t[k - 1])) throw InputError("feedback", "times must increase strictly");
  if (!(r.voltage_limit > 0)) throw InputError("feedback.voltage_limit", "must be positive");
}

ReferencePoint referenceAt(const FeedbackReference& r, double t) {
  if (t <= r.t.front()) return {r.states.front(), r.controls.front(), r.gains.front()};
  if (t >= r.t.back()) return {r.states.back(), r.controls.back(), r.gains.back()};
  const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(r.t.begin(), r.t.end(), t) - r.t.begin()) - 1;
  const double s = (t - r.t[k]) / (r.t[k + 1] - r.t[k]);
  ReferencePoint p{(1 - s) * r.states[k] + s * r.states[k + 1],
                   (1 - s) * r.controls[k] + s * r.controls[k + 1],
                   (1 - s) * r.gains[k] + s * r.gains[k + 1]};
  // θ along the shorter way from knot k, as the file's heading is unwrapped.
  p.state(2) = r.states[k](2) + s * wrapAngle(r.states[k + 1](2) - r.states[k](2));
  return p;
}

Vec6 trackingError(const Vec6& reference, const Vec6& measured) {
  Vec6 e = reference - measured;
  e(2) = wrapAngle(e(2));
  return e;
}

Vec3 feedbackVoltage(const FeedbackReference& r, double t, const Vec6& measured) {
  const ReferencePoint p = referenceAt(r, t);
  const Vec3 U = p.control + p.gain * trackingError(p.state, measured);
  return U.cwiseMax(-r.voltage_limit).cwiseMin(r.voltage_limit);
}

Vec6 measuredState(const Vec6& s, double true_lambda, const MeasuredPoint& point) {
  const double c = std::cos(s(2)), sn = std::sin(s(2));
  const double d_xi = point.offset(0), d_eta = point.offset(1);
  const double yaw_rate = s(5) / true_lambda;  // θ̇
  Vec6 m;
  m << s(0) + c * d_xi - sn * d_eta, s(1) + sn * d_xi + c * d_eta, s(2), s(3) - yaw_rate * d_eta,
      s(4) + yaw_rate * d_xi, point.lambda * yaw_rate;
  return m;
}

Vec6 trueState(const Vec6& m, double true_lambda, const MeasuredPoint& point) {
  const double c = std::cos(m(2)), sn = std::sin(m(2));
  const double d_xi = point.offset(0), d_eta = point.offset(1);
  const double yaw_rate = m(5) / point.lambda;
  Vec6 s;
  s << m(0) - (c * d_xi - sn * d_eta), m(1) - (sn * d_xi + c * d_eta), m(2),
      m(3) + yaw_rate * d_eta, m(4) - yaw_rate * d_xi, true_lambda * yaw_rate;
  return s;
}

SimulationResult simulateClosedLoop(const Vehicle& vehicle, const FeedbackReference& reference,
                                    const MeasuredPoint& point, const Vec6& measured_initial,
                                    SimulationOptions options) {
  validate(reference);
  const double true_lambda = vehicle.lambda();
  const ControlLaw law = [&reference, &point, true_lambda](double t, const SimState& state) {
    return feedbackVoltage(reference, t, measuredState(state.head<6>(), true_lambda, point));
  };
  options.t_end = reference.t.back();
  options.breakpoints = reference.t;
  SimState initial = SimState::Zero();
  initial.head<6>() = trueState(measured_initial, true_lambda, point);
  return simulate(vehicle, initial, reference.t.front(), law, {}, options);
}

}  // namespace omniplan
