#include "omniplan/dynamics/simulate.hpp"

#include <algorithm>
#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <utility>

#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"

namespace omniplan {

SimState stateDerivative(const Vehicle& vehicle, const SimState& state, const Vec3& U) {
  const Vec3 v = state.segment<3>(3);
  SimState d;
  d.segment<3>(0) = poseRate(vehicle, state(2), v);  // (ẋ, ẏ, θ̇)
  d.segment<3>(3) = vdot(vehicle, v, U);             // v̇
  d.segment<3>(6) = vehicle.sigma() * v;             // χ̇ = Σ v
  return d;
}

namespace {

namespace odeint = boost::numeric::odeint;
// odeint's default range algebra on a fixed-size array: no allocation, no Eigen adaptor needed.
using OdeState = std::array<double, 9>;
using Dopri5 = odeint::runge_kutta_dopri5<OdeState>;
using DenseStepper = odeint::result_of::make_dense_output<Dopri5>::type;

Eigen::Map<const SimState> asSim(const OdeState& x) {
  return Eigen::Map<const SimState>(x.data());
}

OdeState toOde(const SimState& s) {
  OdeState x;
  Eigen::Map<SimState>(x.data()) = s;
  return x;
}

// The right-hand side on one segment between breakpoints. The control is read at
// min(t, control_time_limit): the last stage of a Dormand–Prince step sits exactly on the
// segment end, where a zero-order-hold table already holds the next row; the integration of
// this segment must see the row that holds up to (but not at) the breakpoint.
struct SegmentRhs {
  const Vehicle* vehicle;
  const ControlLaw* control;
  double control_time_limit;
  void operator()(const OdeState& x, OdeState& dxdt, double t) const {
    const auto s = asSim(x);
    const Vec3 U = (*control)(std::min(t, control_time_limit), s);
    Eigen::Map<SimState>(dxdt.data()) = stateDerivative(*vehicle, s, U);
  }
};

std::string shortNumber(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  return text;
}

void validate(const SimulationOptions& o, double t0) {
  auto positive = [](double x, const char* field) {
    if (!(std::isfinite(x) && x > 0)) throw InputError(field, "must be a positive finite number");
  };
  if (!std::isfinite(t0)) throw InputError("simulation.t0", "must be finite");
  if (!(std::isfinite(o.t_end) && o.t_end > t0))
    throw InputError("simulation.t_end", "must be finite and after the start time");
  positive(o.abs_tol, "simulation.abs_tol");
  positive(o.rel_tol, "simulation.rel_tol");
  positive(o.max_step, "simulation.max_step");
  positive(o.sample_interval, "simulation.sample_interval");
  positive(o.event_tolerance, "simulation.event_tolerance");
  for (double b : o.breakpoints)
    if (!std::isfinite(b)) throw InputError("simulation.breakpoints", "must be finite");
  // Estimated before anything is allocated or stepped (each step advances at most max_step).
  const double span = o.t_end - t0;
  if (span / o.sample_interval > static_cast<double>(o.max_samples))
    throw SimulationError(SimulationError::Kind::kTooManySamples,
                          "simulation: " + shortNumber(span) + " s at one sample every " +
                              shortNumber(o.sample_interval) + " s is more than " +
                              std::to_string(o.max_samples) + " samples");
  if (span / o.max_step > static_cast<double>(o.max_steps))
    throw SimulationError(SimulationError::Kind::kTooManySteps,
                          "simulation: " + shortNumber(span) + " s at steps of at most " +
                              shortNumber(o.max_step) + " s is more than " +
                              std::to_string(o.max_steps) + " steps");
}

bool allFinite(const OdeState& x) {
  return std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); });
}

// State, samples and events of one run; the integration loop lives in simulate().
class Run {
 public:
  Run(const ControlLaw& control, const std::vector<EventFunction>& events,
      const SimulationOptions& options, double t0)
      : control_(control),
        events_(events),
        options_(options),
        t0_(t0),
        g_previous_(events.size(), 0.0) {
    result_.first_event_time.assign(events.size(), std::nullopt);
    const double span = options.t_end - t0;
    const auto expected = static_cast<std::size_t>(span / options.sample_interval) + 2;
    result_.t.reserve(expected);
    result_.states.reserve(expected);
    result_.controls.reserve(expected);
  }

  SimulationResult& result() { return result_; }

  void addSample(double t, const SimState& s) {
    result_.t.push_back(t);
    result_.states.push_back(s);
    result_.controls.push_back(control_(t, s));
  }

  // Samples t0 + k·interval in (.., up_to], read from the dense output of the last step.
  void addSamplesUpTo(const DenseStepper& stepper, double up_to) {
    const double end_guard = 1e-9 * options_.sample_interval;  // t_end gets its own sample
    for (;;) {
      const double ts = t0_ + static_cast<double>(next_sample_) * options_.sample_interval;
      if (ts > up_to || ts > options_.t_end - end_guard) return;
      OdeState x;
      stepper.calc_state(ts, x);
      addSample(ts, asSim(x));
      ++next_sample_;
    }
  }

  bool anyPending() const {
    for (const auto& fired : result_.first_event_time)
      if (!fired) return true;
    return false;
  }

  // Events at a single point (the start, and the start of each segment where the control may
  // jump): an event fires here if g ≤ 0 and it was > 0 just before (or this is t0).
  std::optional<double> checkPoint(double t, const SimState& s, bool first) {
    const Vec3 U = control_(t, s);
    std::optional<double> fired_at;
    for (std::size_t e = 0; e < events_.size(); ++e) {
      if (result_.first_event_time[e]) continue;
      const double g = events_[e].g(t, s, U);
      if (g <= 0 && (first || g_previous_[e] > 0)) {
        result_.first_event_time[e] = t;
        fired_at = t;
      }
      g_previous_[e] = g;
    }
    return fired_at;
  }

  // Events in the accepted step (ta, tb]: g is checked at a few interior points and the end,
  // and a crossing from > 0 to ≤ 0 is located by bisection on the dense-output interpolant.
  // Returns the earliest firing time in this step, if any.
  std::optional<double> checkStep(const DenseStepper& stepper, double ta, double tb,
                                  double control_time_limit) {
    if (!anyPending()) return std::nullopt;
    constexpr int kSubintervals = 4;  // catches sign changes faster than a step
    std::optional<double> earliest;
    double tp = ta;
    for (int j = 1; j <= kSubintervals; ++j) {
      const double tj = j == kSubintervals ? tb : ta + (tb - ta) * j / kSubintervals;
      OdeState x;
      if (j == kSubintervals)
        x = stepper.current_state();
      else
        stepper.calc_state(tj, x);
      const auto s = asSim(x);
      const Vec3 U = control_(std::min(tj, control_time_limit), s);
      for (std::size_t e = 0; e < events_.size(); ++e) {
        if (result_.first_event_time[e]) continue;
        const double g = events_[e].g(tj, s, U);
        if (g <= 0 && g_previous_[e] > 0) {
          const double te = locate(stepper, events_[e], tp, tj, control_time_limit);
          result_.first_event_time[e] = te;
          if (!earliest || te < *earliest) earliest = te;
        }
        g_previous_[e] = g;
      }
      tp = tj;
    }
    return earliest;
  }

  // With stop_at_first_event, events found later in the same step than the stop are not
  // part of this run.
  void forgetEventsAfter(double t_stop) {
    for (auto& fired : result_.first_event_time)
      if (fired && *fired > t_stop) fired.reset();
  }

 private:
  // Bisection keeping g(lo) > 0 ≥ g(hi); returns hi, where the condition already fails.
  double locate(const DenseStepper& stepper, const EventFunction& event, double lo, double hi,
                double control_time_limit) const {
    while (hi - lo > options_.event_tolerance) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;  // interval at machine resolution
      OdeState x;
      stepper.calc_state(mid, x);
      const auto s = asSim(x);
      const double g = event.g(mid, s, control_(std::min(mid, control_time_limit), s));
      if (g > 0)
        lo = mid;
      else
        hi = mid;
    }
    return hi;
  }

  const ControlLaw& control_;
  const std::vector<EventFunction>& events_;
  const SimulationOptions& options_;
  double t0_;
  std::vector<double> g_previous_;
  std::size_t next_sample_ = 1;  // sample 0 is t0
  SimulationResult result_;
};

// Segment ends: the breakpoints strictly inside (t0, t_end), then t_end.
std::vector<double> segmentEnds(const SimulationOptions& o, double t0) {
  const double guard = 1e-12 * std::max(1.0, std::abs(o.t_end));
  std::vector<double> ends;
  for (double b : o.breakpoints)
    if (b > t0 + guard && b < o.t_end - guard) ends.push_back(b);
  std::sort(ends.begin(), ends.end());
  ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
  ends.push_back(o.t_end);
  return ends;
}

}  // namespace

SimulationResult simulate(const Vehicle& vehicle, const SimState& initial, double t0,
                          const ControlLaw& control, const std::vector<EventFunction>& events,
                          const SimulationOptions& options) {
  validate(options, t0);
  if (!initial.allFinite()) throw InputError("simulation.initial", "must be finite");
  Run run(control, events, options, t0);
  run.addSample(t0, initial);
  if (run.checkPoint(t0, initial, true) && options.stop_at_first_event) return run.result();

  DenseStepper stepper =
      odeint::make_dense_output(options.abs_tol, options.rel_tol, options.max_step, Dopri5());
  OdeState x = toOde(initial);
  double t = t0;
  double dt = std::min(options.max_step, 1e-3);
  std::optional<double> stop_time;

  for (double segment_end : segmentEnds(options, t0)) {
    if (t > t0 && run.checkPoint(t, asSim(x), false) && options.stop_at_first_event) {
      stop_time = t;
      break;
    }
    SegmentRhs rhs{&vehicle, &control, std::nextafter(segment_end, t0)};
    stepper.initialize(x, t, std::min(dt, segment_end - t));
    bool last_step = false;
    while (!last_step) {
      const double remaining = segment_end - stepper.current_time();
      if (stepper.current_time_step() >= remaining) {
        // Land exactly on the segment end; keep the controller's step for the next segment.
        dt = stepper.current_time_step();
        stepper.initialize(stepper.current_state(), stepper.current_time(), remaining);
        last_step = true;
      }
      const auto [ta, tb_raw] = stepper.do_step(rhs);
      if (++run.result().steps > options.max_steps)
        throw SimulationError(SimulationError::Kind::kTooManySteps,
                              "simulation: more than " + std::to_string(options.max_steps) +
                                  " integrator steps before t = " + shortNumber(tb_raw) + " s");
      if (!allFinite(stepper.current_state()))
        throw SimulationError(
            SimulationError::Kind::kNonFinite,
            "simulation: the state became non-finite at t = " + shortNumber(tb_raw) + " s");
      // The clamped last step may be cut by the controller; it ends on the segment end only if
      // it was accepted at full length. An unclamped step can also reach the end by round-off of
      // the accumulated step times: that ends the segment too, or the next step would overshoot.
      last_step = tb_raw >= segment_end - 1e-12 * std::max(1.0, std::abs(segment_end));
      const double tb = last_step ? segment_end : tb_raw;
      if (!last_step) dt = stepper.current_time_step();
      const auto fired = run.checkStep(stepper, ta, tb, rhs.control_time_limit);
      if (fired && options.stop_at_first_event) {
        run.forgetEventsAfter(*fired);
        run.addSamplesUpTo(stepper, *fired);
        if (run.result().t.back() != *fired) {  // unless a grid sample fell on it
          OdeState xs;
          stepper.calc_state(*fired, xs);
          run.addSample(*fired, asSim(xs));
        }
        stop_time = fired;
        break;
      }
      run.addSamplesUpTo(stepper, tb);
    }
    if (stop_time) break;
    x = stepper.current_state();
    t = segment_end;
  }
  if (!stop_time)
    run.addSample(options.t_end, asSim(x));
  else if (run.result().t.back() != *stop_time)
    run.addSample(*stop_time, asSim(x));  // stopped at a segment start
  return std::move(run.result());
}

// ---- Control laws ----

ControlLaw constantControl(const Vec3& U) {
  return [U](double, const SimState&) { return U; };
}

ControlLaw tableControl(std::vector<double> t, std::vector<Vec3> U, bool zero_order_hold) {
  if (t.empty()) throw InputError("control.t", "the table must have at least one row");
  if (t.size() != U.size())
    throw InputError("control.U", "must have as many rows as control.t (" +
                                      std::to_string(t.size()) + "), has " +
                                      std::to_string(U.size()));
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k])) throw InputError("control.t", "must be finite");
    if (k > 0 && !(t[k] > t[k - 1]))
      throw InputError("control.t", "times must be strictly increasing");
    if (!U[k].allFinite()) throw InputError("control.U", "must be finite");
  }
  return
      [t = std::move(t), U = std::move(U), zero_order_hold](double time, const SimState&) -> Vec3 {
        if (time <= t.front()) return U.front();
        if (time >= t.back()) return U.back();
        // t[k] ≤ time < t[k+1]
        const std::size_t k =
            static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin()) - 1;
        if (zero_order_hold) return U[k];
        const double s = (time - t[k]) / (t[k + 1] - t[k]);
        return (1 - s) * U[k] + s * U[k + 1];
      };
}

ControlLaw trackingControl(const Vehicle& vehicle, std::function<Vec3(double)> v_ref,
                           std::function<Vec3(double)> vdot_ref, double gain) {
  if (!std::isfinite(gain)) throw InputError("control.gain", "must be finite");
  // The law owns a copy of the vehicle so it cannot outlive it.
  return [vehicle, v_ref = std::move(v_ref), vdot_ref = std::move(vdot_ref), gain](
             double t, const SimState& state) -> Vec3 {
    const Vec3 reference = v_ref(t);
    const Vec3 v = state.segment<3>(3);
    return inverseDynamics(vehicle, reference, vdot_ref(t) + gain * (reference - v));
  };
}

}  // namespace omniplan
