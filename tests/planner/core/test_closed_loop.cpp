// Closed-loop verification (closed_loop.hpp) on a motion of the paper's vehicle: the exact vehicle
// tracks to 1 mm and passes; a perturbed vehicle is measured at the file's centre of mass; the
// band envelopes every run; a failing run is the worst and fails the report.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "omniplan/core/closed_loop.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"

using namespace omniplan;

namespace {

// The open-loop response of the paper's vehicle to smooth voltages, knots every 50 ms, as a
// refined trajectory with linear controls; and an open map around it with its start and end.
struct Fixture {
  Trajectory trajectory;
  Map map;
};

Fixture motion() {
  Fixture f;
  Trajectory& tr = f.trajectory;
  tr.map = "test";
  tr.vehicle = paperSymmetricParams();
  tr.vehicle.com_offset = 0.01;
  tr.stage = "refined";
  tr.control_interpolation = ControlInterpolation::Linear;
  tr.reaction_margin = 1;
  tr.voltage_limit = 40;
  const Vehicle vehicle(tr.vehicle);
  for (int k = 0; k <= 50; ++k) {
    const double t = 0.05 * k;
    tr.t.push_back(t);
    // Ramps to rest at the end: U ∝ sin(π t / T) shapes.
    const double s = std::sin(kPi * t / 2.5);
    tr.controls.push_back(Vec3(8 * s * std::cos(1.1 * t), -6 * s, 5 * s * std::sin(2.3 * t)));
  }
  SimulationOptions open;
  open.t_end = tr.t.back();
  open.breakpoints = tr.t;
  const SimulationResult run =
      simulate(vehicle, SimState::Zero(), 0, tableControl(tr.t, tr.controls, false), {}, open);
  for (double t : tr.t) {
    const auto j = static_cast<std::size_t>(std::lround(t / open.sample_interval));
    tr.states.push_back(run.states[j].head<6>());
    tr.reactions.push_back(reactions(vehicle, run.states[j].segment<3>(3), run.controls[j]));
  }
  tr.feedback = computeFeedback(tr, TrackingWeights{}, 0);

  Map& m = f.map;
  m.name = "test";
  m.vehicle = std::make_shared<const Vehicle>(vehicle);
  m.bounds_min = Eigen::Vector2d(-20, -20);
  m.bounds_max = Eigen::Vector2d(20, 20);
  m.start = {tr.states[0](0), tr.states[0](1), tr.states[0](2), tr.states[0].tail<3>()};
  const PlanarState& end = tr.states.back();
  m.goal.x = end(0);
  m.goal.y = end(1);
  m.goal.theta = end(2);
  m.goal.stop = false;
  m.limits.voltage = 40;
  m.limits.reaction_margin = 1;
  return f;
}

VehicleCase nominalCase(const Trajectory& tr) {
  return {"nominal", tr.vehicle, {}};
}

}  // namespace

TEST_CASE("closed loop: the exact vehicle tracks to 1 mm and passes", "[closed_loop]") {
  const Fixture f = motion();
  REQUIRE(f.trajectory.states.back().head<2>().norm() > 0.2);
  const ClosedLoopReport report =
      verifyClosedLoop(f.map, f.trajectory, {nominalCase(f.trajectory)});
  REQUIRE(report.runs.size() == 1);
  const ClosedLoopRun& run = report.runs[0];
  CHECK(report.passed);
  CHECK(!report.feedback_computed);
  CHECK(run.max_tracking_error < 1e-3);
  CHECK(run.goal_position_error < 1e-3);
  CHECK(!run.lost_contact);
  // The reactions of the run against the trajectory's own at the knots (the band samples every
  // millisecond, knots every 50: sample 50 k is knot k).
  for (std::size_t k = 0; k < f.trajectory.t.size(); ++k) {
    INFO("knot " << k);
    REQUIRE(report.band.t[50 * k] == Approx(f.trajectory.t[k]).margin(1e-9));
    CHECK((report.band.first[50 * k] - f.trajectory.reactions[k]).cwiseAbs().maxCoeff() < 0.05);
  }
  CHECK(report.band.low == report.band.first);  // one run: the envelope is that run
}

TEST_CASE("closed loop: a perturbed vehicle is measured at the file's centre of mass",
          "[closed_loop]") {
  const Fixture f = motion();
  VehicleCase shifted = nominalCase(f.trajectory);
  shifted.label = "shifted";
  shifted.params.com_offset = 0.03;  // 2 cm off the file's centre of mass
  ClosedLoopOptions options;
  options.initial_error << 0.02, 0, 0, 0, 0, 0;
  ClosedLoopBand band;
  const FeedbackReference reference = feedbackReference(f.trajectory);
  const ClosedLoopRun run = runClosedLoop(f.map, f.trajectory, reference, shifted, options, &band);
  // The measured start is the file's start plus the initial error, whatever the true S.
  CHECK(band.first_tracking.front() == Approx(0.02).epsilon(1e-12));
  CHECK(run.max_tracking_error == Approx(0.02).epsilon(1e-9));
  CHECK(run.max_tracking_error_time == 0);
  // The error decays under the feedback.
  CHECK(band.first_tracking.back() < 0.6 * 0.02);  // 10.9 mm: the vehicle is not the file's
}

TEST_CASE("closed loop: the band envelopes every run, and a failing run is the worst",
          "[closed_loop]") {
  const Fixture f = motion();
  std::vector<VehicleCase> cases{nominalCase(f.trajectory)};
  for (double mass_factor : {0.9, 1.1}) {
    VehicleCase c = nominalCase(f.trajectory);
    c.params.mass *= mass_factor;
    c.label = mass_factor < 1 ? "light" : "heavy";
    c.deviation = {{"mass", mass_factor - 1}};
    cases.push_back(c);
  }
  const ClosedLoopReport report = verifyClosedLoop(f.map, f.trajectory, cases);
  REQUIRE(report.runs.size() == 3);
  CHECK(report.passed);
  const ClosedLoopBand& b = report.band;
  bool wider = false;
  for (std::size_t j = 0; j < b.t.size(); ++j) {
    REQUIRE((b.low[j].array() <= b.first[j].array()).all());
    REQUIRE((b.first[j].array() <= b.high[j].array()).all());
    REQUIRE(b.max_tracking[j] >= b.first_tracking[j]);
    wider = wider || (b.high[j] - b.low[j]).maxCoeff() > 0.1;
  }
  CHECK(wider);  // ±10 % mass moves the reactions by more than 0.1 N somewhere
  // The worst run has the lowest N − ε among the passing ones.
  for (const ClosedLoopRun& r : report.runs)
    CHECK(report.runs[report.worst].min_reaction_margin <= r.min_reaction_margin);

  // A tracking tolerance that only the exact vehicle meets: the perturbed runs fail, one of
  // them is the worst, and the report fails.
  ClosedLoopOptions strict;
  strict.tracking_tolerance = 2e-3;
  const ClosedLoopReport failing = verifyClosedLoop(f.map, f.trajectory, cases, strict);
  CHECK(!failing.passed);
  CHECK(failing.runs[0].passed);
  CHECK(failing.failed == 2);
  CHECK(failing.worst != 0);
  CHECK(!failing.runs[failing.worst].violations.empty());
  CHECK(failing.runs[failing.worst].violations[0].what == ViolationKind::kDeviation);
}

TEST_CASE("closed loop: a trajectory without gains gets default-weight ones", "[closed_loop]") {
  Fixture f = motion();
  const std::vector<FeedbackGain> gains = f.trajectory.feedback->gains;
  f.trajectory.feedback.reset();
  CHECK_THROWS_AS(feedbackReference(f.trajectory), InputError);
  const ClosedLoopReport report =
      verifyClosedLoop(f.map, f.trajectory, {nominalCase(f.trajectory)});
  CHECK(report.feedback_computed);
  CHECK(report.passed);
  CHECK(computeFeedback(f.trajectory, TrackingWeights{}, 0).gains == gains);
}
