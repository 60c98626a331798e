#include "omniplan/dynamics/closed_loop.hpp"

#include <algorithm>
#include <cmath>

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"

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
  const bool rates = !r.departure_rates.empty() || !r.arrival_rates.empty();
  if (rates && (r.departure_rates.size() != n || r.arrival_rates.size() != n))
    throw InputError("feedback.rates", "must have one row per time (" + std::to_string(n) + ")");
}

void setKnotRates(const Vehicle& vehicle, FeedbackReference& r) {
  const std::size_t n = r.t.size();
  const auto rate = [&vehicle](const Vec6& x, const Vec3& U) {
    Vec6 d;
    d << poseRate(vehicle, x(2), x.tail<3>()), vdot(vehicle, x.tail<3>(), U);
    return d;
  };
  r.departure_rates.resize(n);
  r.arrival_rates.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    r.departure_rates[k] = rate(r.states[k], r.controls[k]);
    // Arriving at knot k under a held control: the previous row's.
    const Vec3& arriving = r.hold_controls && k > 0 ? r.controls[k - 1] : r.controls[k];
    r.arrival_rates[k] = rate(r.states[k], arriving);
  }
}

namespace {

// The knot k with t_k ≤ t < t_{k+1}, for t_0 < t < t_n.
std::size_t intervalOf(const std::vector<double>& times, double t) {
  return static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) -
         1;
}

// U_ff at t in interval k at fraction s (linear, or held).
Vec3 controlIn(const FeedbackReference& r, std::size_t k, double s) {
  return r.hold_controls ? r.controls[k] : Vec3((1 - s) * r.controls[k] + s * r.controls[k + 1]);
}

// U_ff at t, held at the ends: referenceAt's control without its state and gain.
Vec3 controlAt(const FeedbackReference& r, double t) {
  if (t <= r.t.front()) return r.controls.front();
  if (t >= r.t.back()) return r.controls.back();
  const std::size_t k = intervalOf(r.t, t);
  return controlIn(r, k, (t - r.t[k]) / (r.t[k + 1] - r.t[k]));
}

}  // namespace

ReferencePoint referenceAt(const FeedbackReference& r, double t) {
  if (t <= r.t.front()) return {r.states.front(), r.controls.front(), r.gains.front()};
  if (t >= r.t.back()) return {r.states.back(), r.controls.back(), r.gains.back()};
  const std::size_t k = intervalOf(r.t, t);
  const double h = r.t[k + 1] - r.t[k], s = (t - r.t[k]) / h;
  ReferencePoint p{Vec6(), controlIn(r, k, s), (1 - s) * r.gains[k] + s * r.gains[k + 1]};
  // θ along the shorter way from knot k, as the file's heading is unwrapped.
  Vec6 next = r.states[k + 1];
  next(2) = r.states[k](2) + wrapAngle(next(2) - r.states[k](2));
  if (r.departure_rates.empty()) {
    p.state = (1 - s) * r.states[k] + s * next;
  } else {
    const double s2 = s * s, s3 = s2 * s;
    p.state = (2 * s3 - 3 * s2 + 1) * r.states[k] + (s3 - 2 * s2 + s) * h * r.departure_rates[k] +
              (3 * s2 - 2 * s3) * next + (s3 - s2) * h * r.arrival_rates[k + 1];
  }
  return p;
}

Vec3 averageControl(const FeedbackReference& r, double t0, double t1) {
  if (!(t1 > t0)) return controlAt(r, t0);
  // ∫ U_ff over [t0, t1] piece by piece: each piece within one interval (or beyond an end) is
  // linear or held, so its integral is its length times the value at its middle.
  Vec3 integral = Vec3::Zero();
  double a = t0;
  while (a < t1) {
    double b = t1;
    if (a >= r.t.front() && a < r.t.back()) b = std::min(t1, r.t[intervalOf(r.t, a) + 1]);
    if (a < r.t.front()) b = std::min(t1, r.t.front());
    const double middle = 0.5 * (a + b);
    integral += (b - a) * controlAt(r, middle);
    a = b;
  }
  return integral / (t1 - t0);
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
