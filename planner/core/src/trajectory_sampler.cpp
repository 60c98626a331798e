#include "omniplan/core/trajectory_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"

namespace omniplan {

namespace {

constexpr double kMaxSamples = 1e7;

void checkTables(const Trajectory& tr) {
  const std::size_t n = tr.t.size();
  if (n < 2) throw InputError("trajectory.t", "needs at least 2 times to sample");
  const auto rows = [n](const char* name, std::size_t size) {
    if (size != n)
      throw InputError(
          std::string("trajectory.") + name,
          "must have one row per time (" + std::to_string(n) + "), has " + std::to_string(size));
  };
  rows("states", tr.states.size());
  rows("controls", tr.controls.size());
  if (tr.feedback) rows("feedback.gains", tr.feedback->gains.size());
  for (std::size_t k = 1; k < n; ++k)
    if (!(tr.t[k] > tr.t[k - 1]))
      throw InputError("trajectory.t[" + std::to_string(k) + "]", "times must increase strictly");
}

}  // namespace

TrajectorySampler::TrajectorySampler(Trajectory trajectory)
    : trajectory_((checkTables(trajectory), std::move(trajectory))), vehicle_(trajectory_.vehicle) {
  const Trajectory& tr = trajectory_;
  reference_.t = tr.t;
  reference_.states = tr.states;
  reference_.controls = tr.controls;
  reference_.gains = tr.feedback ? tr.feedback->gains
                                 : std::vector<FeedbackGain>(tr.t.size(), FeedbackGain::Zero());
  reference_.voltage_limit = tr.voltage_limit;
  reference_.hold_controls = tr.control_interpolation == ControlInterpolation::ZeroOrderHold;
  setKnotRates(vehicle_, reference_);
}

TrajectorySample TrajectorySampler::sample(double t) const {
  const ReferencePoint p = referenceAt(reference_, t);
  TrajectorySample out;
  out.t = std::clamp(t, startTime(), endTime());
  out.state = p.state;
  out.control = p.control;
  out.gain = p.gain;
  const Vec3 v = out.state.tail<3>();
  out.pose_rate = poseRate(vehicle_, out.state(2), v);
  out.wheel_rates = wheelRates(vehicle_, v);
  out.reactions = reactions(vehicle_, v, out.control);
  return out;
}

std::vector<TrajectorySample> TrajectorySampler::samplesAtRate(double rate_hz) const {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz))
    throw InputError::option("rate", "must be a positive number of samples per second");
  const double t0 = startTime(), duration = endTime() - t0;
  if (duration * rate_hz + 2 > kMaxSamples)
    throw InputError::option("rate", "gives more than 10^7 samples over the trajectory's " +
                                         std::to_string(duration) + " s");
  // Times as t_0 + j / rate (no accumulated sum), and t_n itself last.
  const auto last = static_cast<std::size_t>(std::floor(duration * rate_hz));
  std::vector<TrajectorySample> samples;
  samples.reserve(last + 2);
  for (std::size_t j = 0; j <= last; ++j) {
    const double t = t0 + static_cast<double>(j) / rate_hz;
    if (t < endTime()) samples.push_back(sample(t));
  }
  samples.push_back(sample(endTime()));
  return samples;
}

std::vector<TrajectorySample> TrajectorySampler::samplesAtKnots() const {
  std::vector<TrajectorySample> samples;
  samples.reserve(trajectory_.t.size());
  for (double t : trajectory_.t) samples.push_back(sample(t));
  return samples;
}

}  // namespace omniplan
