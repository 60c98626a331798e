// Closed-loop verification (closed_loop.hpp) on a motion of the paper's vehicle: the exact vehicle
// tracks to 1 mm and passes; a perturbed vehicle is measured at the file's centre of mass; the
// band envelopes every run; a failing run is the worst and fails the report; checkRobustness
// (robustness.hpp) runs the corner check, the closed loop and the margins in one call.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "omniplan/core/closed_loop.hpp"
#include "omniplan/core/robustness.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"
#include "test_support/reference_motion.hpp"

using namespace omniplan;
using omniplan::test_support::Fixture;
using omniplan::test_support::motion;

namespace {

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
  CHECK(band.first_tracking.back() < 0.6 * 0.02);  // not to 0: the vehicle is not the file's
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
  // them is the worst, and the report fails (default weights: 0.15 mm exact, 1.0 mm at ±10 %).
  ClosedLoopOptions strict;
  strict.tracking_tolerance = 0.5e-3;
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

namespace {
// The robust maps' block (maps/robust/*.json): mass ±10 %, com_height ±2 cm, com_offset 1 cm,
// motor_c1 ±5 %.
ParameterUncertainty robustMapsBlock() {
  ParameterUncertainty u;
  u.mass = 0.1;
  u.com_height = 0.02;
  u.com_offset = 0.01;
  u.motor_c1 = 0.05;
  return u;
}
}  // namespace

TEST_CASE("closed-loop cases: the nominal vehicle, every vertex, seeded samples in the box",
          "[closed_loop][cases]") {
  const VehicleParams nominal = paperSymmetricParams();
  const ParameterUncertainty u = robustMapsBlock();
  const std::vector<VehicleCase> cases = robustCases(nominal, u, 30, 7);
  // 2³ scalar corners × 8 offset directions.
  REQUIRE(cases.size() == 1 + 64 + 30);
  CHECK(cases[0].label == "nominal");
  CHECK(cases[0].params.mass == nominal.mass);
  CHECK(cases[1].label == "vertex 1");
  CHECK(cases[64].label == "vertex 64");
  CHECK(cases[65].label == "sample 1");
  CHECK(cases.back().label == "sample 30");
  const std::vector<ParameterDeviation> vertices = boxRimVertices(u);
  for (std::size_t k = 0; k < vertices.size(); ++k) {
    REQUIRE(std::hypot(vertices[k].com_offset_xi, vertices[k].com_offset_eta) == Approx(0.01));
    const VehicleParams expected = perturbedParams(nominal, vertices[k]);
    REQUIRE(cases[1 + k].params.mass == expected.mass);
    REQUIRE(cases[1 + k].params.com_offset_xi == expected.com_offset_xi);
    REQUIRE(cases[1 + k].deviation.at("com_offset_eta") == vertices[k].com_offset_eta);
  }
  // Samples: inside the box, by their own deviation and by their parameters.
  for (std::size_t k = 65; k < cases.size(); ++k) {
    const nlohmann::json& d = cases[k].deviation;
    REQUIRE(std::abs(d.at("mass").get<double>()) <= 0.1);
    REQUIRE(std::abs(d.at("com_height").get<double>()) <= 0.02);
    REQUIRE(std::abs(d.at("motor_c1").get<double>()) <= 0.05);
    REQUIRE(d.at("yaw_inertia") == 0);
    REQUIRE(std::hypot(d.at("com_offset_xi").get<double>(), d.at("com_offset_eta").get<double>()) <=
            0.01);
    REQUIRE(cases[k].params.mass == Approx(nominal.mass * (1 + d.at("mass").get<double>())));
    REQUIRE(cases[k].params.com_offset_xi == d.at("com_offset_xi").get<double>());
  }
  // The same seed, the same vehicles; another seed, other samples but the same vertices.
  const std::vector<VehicleCase> again = robustCases(nominal, u, 30, 7);
  const std::vector<VehicleCase> other = robustCases(nominal, u, 30, 8);
  for (std::size_t k = 0; k < cases.size(); ++k) {
    REQUIRE(again[k].deviation == cases[k].deviation);
    REQUIRE(again[k].params.mass == cases[k].params.mass);
  }
  CHECK(other[64].deviation == cases[64].deviation);
  CHECK(other[65].deviation != cases[65].deviation);
  // No box: the nominal vehicle alone, whatever the samples.
  CHECK(robustCases(nominal, ParameterUncertainty{}, 30, 7).size() == 1);
}

TEST_CASE("closed-loop cases: a trajectory that holds for the nominal vehicle only is caught",
          "[closed_loop][cases]") {
  Fixture f = motion();
  // ε just below the nominal closed loop's min N_i: the nominal vehicle keeps it, a vehicle 10 %
  // lighter (reactions ∝ mass to first order) cannot.
  const ClosedLoopReport nominal_only =
      verifyClosedLoop(f.map, f.trajectory, {nominalCase(f.trajectory)});
  REQUIRE(nominal_only.passed);
  const double min_reaction =
      f.map.limits.reaction_margin + nominal_only.runs[0].min_reaction_margin;
  REQUIRE(min_reaction > 5);  // N: a light vehicle loses far more than the 0.05 N kept below
  f.map.limits.reaction_margin = min_reaction - 0.05;
  const std::vector<VehicleCase> cases =
      robustCases(f.trajectory.vehicle, robustMapsBlock(), 20, 3);
  const ClosedLoopReport report = verifyClosedLoop(f.map, f.trajectory, cases);
  CHECK(report.runs[0].passed);
  CHECK(!report.passed);
  CHECK(report.failed > 0);
  CHECK(report.below_margin > 0);
  const ClosedLoopRun& worst = report.runs[report.worst];
  CHECK(!worst.passed);
  CHECK(worst.label != "nominal");
  CHECK(worst.min_reaction_margin < -0.05);
  // The worst is a vertex or sample with the lowest N − ε of all.
  for (const ClosedLoopRun& r : report.runs)
    CHECK(worst.min_reaction_margin <= r.min_reaction_margin);
  CHECK(worst.deviation.at("mass").get<double>() < 0);  // a light vehicle
  const nlohmann::json summary = report.summaryJson();
  CHECK(summary.at("passed") == false);
  CHECK(summary.at("runs") == cases.size());
  CHECK(summary.at("worst").at("label") == worst.label);
}

TEST_CASE("closed loop: progress after each run", "[closed_loop][cases]") {
  const Fixture f = motion();
  ClosedLoopOptions options;
  std::vector<std::size_t> calls;
  options.progress = [&](std::size_t done, std::size_t total) {
    REQUIRE(total == 5);
    calls.push_back(done);
  };
  verifyClosedLoop(f.map, f.trajectory, std::vector<VehicleCase>(5, nominalCase(f.trajectory)),
                   options);
  CHECK(calls == std::vector<std::size_t>{1, 2, 3, 4, 5});
}

TEST_CASE("robustness: one call runs the corner check, the closed loop and suggests margins",
          "[closed_loop][robustness]") {
  Fixture f = motion();
  const ParameterUncertainty u = robustMapsBlock();
  f.map.uncertainty = u;
  RobustnessOptions options;
  options.samples = 10;
  options.seed = 3;
  const RobustnessReport held = checkRobustness(f.map, f.trajectory, options);
  REQUIRE(held.open_loop);
  CHECK(held.open_loop->toJson() == checkRobustVertices(f.map, f.trajectory).toJson());
  CHECK(held.open_loop->passed());
  REQUIRE(held.closed_loop);
  const std::vector<VehicleCase> cases = robustCases(f.trajectory.vehicle, u, 10, 3);
  CHECK(held.vertices == boxRimVertices(u).size());
  CHECK(held.samples == 10);
  REQUIRE(held.closed_loop->runs.size() == cases.size());
  for (std::size_t k = 0; k < cases.size(); ++k)
    REQUIRE(held.closed_loop->runs[k].deviation == cases[k].deviation);
  CHECK(held.closed_loop->passed);
  CHECK(!held.next_margins);

  // ε just below the nominal closed loop's min N_i (as above): the light vehicles fail open loop
  // at the corners and in closed loop.
  f.map.limits.reaction_margin += held.closed_loop->runs[0].min_reaction_margin - 0.05;
  options.applied_margins.reaction_margin_raise = 0.25;
  const RobustnessReport short_of = checkRobustness(f.map, f.trajectory, options);
  REQUIRE(short_of.open_loop);
  CHECK(!short_of.open_loop->passed());
  REQUIRE(short_of.closed_loop);
  CHECK(!short_of.closed_loop->passed);
  REQUIRE(short_of.next_margins);
  const VerificationOptions& tolerances = options.closed_loop.verification;
  const std::optional<RetighteningMargins> expected =
      nextRetightening(*short_of.closed_loop, options.applied_margins, std::nullopt,
                       tolerances.reaction_tolerance, tolerances.clearance_tolerance);
  REQUIRE(expected);
  CHECK(short_of.next_margins->reaction_margin_raise == expected->reaction_margin_raise);
  CHECK(short_of.next_margins->reaction_margin_raise > 0.25 + 0.1);  // grown from the applied
  // `plan`'s order: no closed loop after a failed corner check.
  options.closed_loop_needs_open_loop = true;
  const RobustnessReport refused = checkRobustness(f.map, f.trajectory, options);
  CHECK(refused.open_loop);
  CHECK(!refused.closed_loop);
  CHECK(!refused.next_margins);
  // `verify`'s: the closed loop alone; an empty box given overrides the map's: the nominal run.
  options.closed_loop_needs_open_loop = false;
  options.open_loop = false;
  CHECK(!checkRobustness(f.map, f.trajectory, options).open_loop);
  options.uncertainty = ParameterUncertainty{};
  const RobustnessReport nominal = checkRobustness(f.map, f.trajectory, options);
  REQUIRE(nominal.closed_loop);
  CHECK(nominal.closed_loop->runs.size() == 1);
  CHECK(nominal.vertices == 0);
  CHECK(nominal.samples == 0);
}

TEST_CASE("robustness: the raised reserves of a re-tightening", "[robustness]") {
  Map map = motion().map;
  map.uncertainty = robustMapsBlock();
  map.uncertainty.reaction_reserve = 0.5;
  RetighteningMargins margins;
  margins.reaction_margin_raise = 1.25;
  margins.friction_lowering = 0.75;
  margins.clearance_raise = 0.004;
  Map raised = withRaisedReserves(map, margins);
  CHECK(raised.uncertainty.reaction_reserve == 1.75);
  CHECK(raised.uncertainty.clearance_reserve == 0.004);
  CHECK(raised.uncertainty.friction_reserve == 0);  // no μ: no no-slip rows to tighten
  CHECK(raised.limits.reaction_margin == map.limits.reaction_margin);  // the nominal rows stay
  map.limits.friction = 1.0;
  raised = withRaisedReserves(map, margins);
  CHECK(raised.uncertainty.friction_reserve == 0.5);  // at most μ/2
}
