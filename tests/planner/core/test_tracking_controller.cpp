// TrackingController (tracking_controller.hpp): the closed loop's law, to the bit; its command's
// parts (feed-forward, wrapped error, clamp and the saturation flag); refused without gains.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "omniplan/core/tracking_controller.hpp"
#include "omniplan/core/trajectory_sampler.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"
#include "test_support/reference_motion.hpp"

using namespace omniplan;

TEST_CASE("controller: the voltages of the closed-loop verification's law", "[controller]") {
  const Trajectory tr = test_support::motion().trajectory;
  const FeedbackReference reference = feedbackReference(tr);
  const TrackingController controller(tr);
  const TrajectorySampler sampler(tr);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> time(-0.2, 2.7), error(-0.05, 0.05);
  for (int j = 0; j < 300; ++j) {
    const double t = time(rng);
    Vec6 measured = sampler.sample(t).state;
    for (int i = 0; i < 6; ++i) measured(i) += error(rng);
    const Vec3 law = feedbackVoltage(reference, t, measured);
    CHECK(controller.voltages(t, measured) == law);
    const TrackingCommand c = controller.command(t, measured);
    CHECK(c.voltages == law);
    CHECK(c.feedforward == sampler.sample(t).control);
    CHECK(c.error == trackingError(sampler.sample(t).state, measured));
  }
}

TEST_CASE("controller: the exact reference gives U_ff, a large error is clamped and flagged",
          "[controller]") {
  const Trajectory tr = test_support::motion().trajectory;
  const TrackingController controller(tr);
  const TrajectorySampler sampler(tr);
  const double t = 1.23;
  const TrajectorySample s = sampler.sample(t);
  const TrackingCommand exact = controller.command(t, s.state);
  CHECK(exact.error.isZero(0));
  CHECK(exact.voltages == s.control);
  CHECK(!exact.saturated);
  Vec6 far = s.state;
  far(0) -= 1.0;  // 1 m behind in x: K e is hundreds of volts
  const TrackingCommand clamped = controller.command(t, far);
  CHECK(clamped.saturated);
  CHECK(clamped.voltages.cwiseAbs().maxCoeff() == controller.voltageLimit());
  // The heading error is wrapped: θ measured 2π off is no error.
  Vec6 turned = s.state;
  turned(2) += 2 * kPi;
  CHECK(controller.command(t, turned).error.cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("controller: a trajectory without gains is refused, naming the field", "[controller]") {
  Trajectory tr = test_support::motion().trajectory;
  tr.feedback.reset();
  try {
    TrackingController controller(tr);
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK(e.field() == "trajectory.feedback");
  }
}

TEST_CASE("controller: with a loop period, U_ff is the file's mean over the period",
          "[controller]") {
  const Trajectory tr = test_support::motion().trajectory;
  const FeedbackReference reference = feedbackReference(tr);
  const TrackingController at_1khz(tr, 1e-3), every_20ms(tr, 0.02);
  const TrajectorySampler sampler(tr);
  for (double t : {0.0, 0.3337, 1.0, 2.49, 2.6}) {
    const Vec6 x = sampler.sample(t).state;
    CHECK(at_1khz.command(t, x).feedforward == averageControl(reference, t, t + 1e-3));
    CHECK(every_20ms.command(t, x).voltages == averageControl(reference, t, t + 0.02));
    CHECK(every_20ms.voltages(t, x) == every_20ms.command(t, x).voltages);
  }
  for (double period : {-1e-3, std::nan("")}) {
    try {
      TrackingController controller(tr, period);
      FAIL("accepted");
    } catch (const InputError& e) {
      CHECK(e.field() == "period");
    }
  }
}
