// TrajectorySampler (trajectory_sampler.hpp): at the knots it gives the file's own rows; between
// them the closed loop's reference (referenceAt) and the replay's controls (tableControl); the
// derived columns are the model's; samples at a rate end at t_n; bad tables name their field.
// Also that a sample and a controller command allocate nothing (this program's counter).
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "omniplan/core/tracking_controller.hpp"
#include "omniplan/core/trajectory_sampler.hpp"
#include "omniplan/dynamics/error.hpp"
#include "test_support/allocation_counter.hpp"
#include "test_support/reference_motion.hpp"

using namespace omniplan;

namespace {

// Random times in [t_0, t_n], and a few outside it.
std::vector<double> someTimes(const Trajectory& tr, int count) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> within(tr.t.front(), tr.t.back());
  std::vector<double> times{tr.t.front() - 1, tr.t.back() + 1};
  for (int j = 0; j < count; ++j) times.push_back(within(rng));
  return times;
}

}  // namespace

TEST_CASE("sampler: at each knot, the file's own state, control, gain and reactions", "[sampler]") {
  const Trajectory tr = test_support::motion().trajectory;
  const TrajectorySampler sampler(tr);
  const std::vector<TrajectorySample> knots = sampler.samplesAtKnots();
  REQUIRE(knots.size() == tr.t.size());
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    CHECK(knots[k].t == tr.t[k]);
    CHECK(knots[k].state == tr.states[k]);
    CHECK(knots[k].control == tr.controls[k]);
    CHECK(knots[k].gain == tr.feedback->gains[k]);
    CHECK((knots[k].reactions - tr.reactions[k]).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("sampler: between knots, the closed loop's reference and the replay's controls",
          "[sampler]") {
  Trajectory tr = test_support::motion().trajectory;
  const FeedbackReference reference = feedbackReference(tr);
  const TrajectorySampler linear(tr);
  const ControlLaw linear_replay = tableControl(tr.t, tr.controls, false);
  tr.control_interpolation = ControlInterpolation::ZeroOrderHold;
  const TrajectorySampler held(tr);
  const ControlLaw held_replay = tableControl(tr.t, tr.controls, true);
  const Vehicle vehicle(tr.vehicle);
  for (double t : someTimes(tr, 200)) {
    const TrajectorySample s = linear.sample(t);
    const ReferencePoint p = referenceAt(reference, t);
    CHECK(s.state == p.state);
    CHECK(s.control == p.control);
    CHECK(s.gain == p.gain);
    CHECK(s.control == linear_replay(t, SimState::Zero()));
    CHECK(held.sample(t).control == held_replay(t, SimState::Zero()));
    const Vec3 v = s.state.tail<3>();
    CHECK(s.pose_rate == poseRate(vehicle, s.state(2), v));
    CHECK(s.wheel_rates == wheelRates(vehicle, v));
    CHECK(s.reactions == reactions(vehicle, v, s.control));
    CHECK(s.t == std::clamp(t, tr.t.front(), tr.t.back()));
  }
}

TEST_CASE("sampler: the heading goes the short way round between knots", "[sampler]") {
  Trajectory tr = test_support::motion().trajectory;
  tr.states[1](2) = kPi - 0.1;
  tr.states[2](2) = -kPi + 0.1;  // 0.2 rad on, across ±π
  const TrajectorySampler sampler(tr);
  const double mid = 0.5 * (tr.t[1] + tr.t[2]);
  CHECK(std::abs(wrapAngle(sampler.sample(mid).state(2) - kPi)) < 1e-3);  // not 0: the long way
}

TEST_CASE("sampler: the cubic reference follows the motion between knots, the chord does not",
          "[sampler]") {
  // The fixture's knots lie on a simulated motion (every 50 ms): compare both interpolants with
  // that motion every millisecond.
  const Trajectory tr = test_support::motion().trajectory;
  const TrajectorySampler sampler(tr);
  FeedbackReference chord = feedbackReference(tr);
  chord.departure_rates.clear();
  chord.arrival_rates.clear();
  SimulationOptions dense;
  dense.t_end = tr.t.back();
  dense.sample_interval = 1e-3;
  dense.breakpoints = tr.t;
  const SimulationResult run = simulate(Vehicle(tr.vehicle), SimState::Zero(), 0,
                                        tableControl(tr.t, tr.controls, false), {}, dense);
  double cubic_error = 0, chord_error = 0;
  for (std::size_t j = 0; j < run.t.size(); ++j) {
    const Vec6 truth = run.states[j].head<6>();
    cubic_error =
        std::max(cubic_error, (sampler.sample(run.t[j]).state - truth).cwiseAbs().maxCoeff());
    chord_error =
        std::max(chord_error, (referenceAt(chord, run.t[j]).state - truth).cwiseAbs().maxCoeff());
  }
  INFO("cubic " << cubic_error << ", chord " << chord_error);
  CHECK(cubic_error < chord_error / 100);
  CHECK(cubic_error < 1e-4);
}

TEST_CASE("sampler: the reference leaves each knot at the knot's rate", "[sampler]") {
  const Trajectory tr = test_support::motion().trajectory;
  const TrajectorySampler sampler(tr);
  const FeedbackReference reference = feedbackReference(tr);
  const double h = 1e-6;
  for (std::size_t k = 1; k + 1 < tr.t.size(); k += 7) {
    const Vec6 slope =
        (sampler.sample(tr.t[k] + h).state - sampler.sample(tr.t[k] - h).state) / (2 * h);
    CHECK((slope - reference.departure_rates[k]).cwiseAbs().maxCoeff() < 1e-5);
  }
}

TEST_CASE("averageControl: the mean of U_ff over a window, against a brute-force sum",
          "[sampler]") {
  Trajectory tr = test_support::motion().trajectory;
  for (const bool hold : {false, true}) {
    tr.control_interpolation =
        hold ? ControlInterpolation::ZeroOrderHold : ControlInterpolation::Linear;
    FeedbackReference reference = feedbackReference(tr);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> start(-0.1, 2.55), length(1e-4, 0.2);
    for (int j = 0; j < 40; ++j) {
      const double t0 = start(rng), t1 = t0 + length(rng);
      constexpr int kSteps = 20000;
      Vec3 sum = Vec3::Zero();
      for (int q = 0; q < kSteps; ++q)
        sum += referenceAt(reference, t0 + (q + 0.5) * (t1 - t0) / kSteps).control / kSteps;
      // The sum is exact for a linear table up to rounding; a held step costs it ≤ |ΔU| / kSteps.
      CHECK((averageControl(reference, t0, t1) - sum).cwiseAbs().maxCoeff() < (hold ? 2e-3 : 1e-9));
    }
    CHECK(averageControl(reference, 1.0, 1.0) == referenceAt(reference, 1.0).control);
  }
}

TEST_CASE("sampler: samples at a rate start at t_0, step 1/rate and end at t_n", "[sampler]") {
  const Trajectory tr = test_support::motion().trajectory;  // 2.5 s
  const TrajectorySampler sampler(tr);
  const std::vector<TrajectorySample> at_100 = sampler.samplesAtRate(100);
  REQUIRE(at_100.size() == 251);  // 0, 0.01, ..., 2.50 (the last grid time is t_n itself)
  CHECK(at_100.front().t == tr.t.front());
  CHECK(at_100.back().t == tr.t.back());
  for (std::size_t j = 1; j + 1 < at_100.size(); ++j)
    CHECK(at_100[j].t == Approx(tr.t.front() + 0.01 * static_cast<double>(j)).margin(1e-12));
  const std::vector<TrajectorySample> at_3 = sampler.samplesAtRate(3);  // 0, 1/3, ..., 7/3, 2.5
  REQUIRE(at_3.size() == 9);
  CHECK(at_3[7].t == Approx(7.0 / 3));
  CHECK(at_3.back().t == tr.t.back());
}

TEST_CASE("sampler: bad tables and rates name their field", "[sampler]") {
  const Trajectory good = test_support::motion().trajectory;
  const auto refused = [](const Trajectory& tr, const std::string& field) {
    try {
      TrajectorySampler sampler(tr);
      FAIL("accepted");
    } catch (const InputError& e) {
      CHECK(e.field() == field);
    }
  };
  Trajectory tr = good;
  tr.controls.pop_back();
  refused(tr, "trajectory.controls");
  tr = good;
  tr.t[3] = tr.t[2];
  refused(tr, "trajectory.t[3]");
  tr = good;
  tr.feedback->gains.pop_back();
  refused(tr, "trajectory.feedback.gains");
  tr = good;
  tr.t.resize(1);
  tr.states.resize(1);
  tr.controls.resize(1);
  refused(tr, "trajectory.t");
  const TrajectorySampler sampler(good);
  for (double rate : {0.0, -1.0, std::nan(""), 1e12}) {
    CHECK_THROWS_AS(sampler.samplesAtRate(rate), InputError);
  }
}

TEST_CASE("a sample and a controller command allocate nothing", "[sampler][allocation]") {
  const Trajectory tr = test_support::motion().trajectory;
  const TrajectorySampler sampler(tr);
  const TrackingController controller(tr);
  double sum = 0;
  {
    const AllocationCounter zero;
    for (double t = -0.1; t < 2.7; t += 0.001) {
      const TrajectorySample s = sampler.sample(t);
      const TrackingCommand c = controller.command(t, s.state + Vec6::Constant(0.01));
      sum += s.reactions.sum() + c.voltages.sum() + controller.voltages(t, s.state).sum();
    }
    CHECK(zero.count() == 0);
  }
  {
    const AllocationCounter one;
    std::vector<double> values(100, 1.0);
    values.push_back(2.0);
    CHECK(one.count() > 0);  // the counter counts
    sum += values.back();
  }
  CHECK(std::isfinite(sum));
}
