// The OMPL-independent core of the kinodynamic stage: RK4 propagation against the adaptive
// simulator, sub-step margins against brute force, the admissible polytope and its sampler.
#include <catch2/catch.hpp>
#include <random>

#include "omniplan/constraints/no_slip_condition.hpp"
#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/simulate.hpp"
#include "omniplan/kinodynamic/kinodynamic_model.hpp"

using namespace omniplan;

namespace {

Map testMap(const char* name) {
  return loadMap(std::string(OMNIPLAN_TEST_DATA_DIR) + "/kinodynamic/" + name);
}

class StdUniform : public UniformSource {
 public:
  explicit StdUniform(unsigned seed) : engine_(seed) {}
  double uniform01() override { return std::uniform_real_distribution<double>(0, 1)(engine_); }

 private:
  std::mt19937 engine_;
};

PlanarState planar(const SimState& s) {
  return s.head<6>();
}

}  // namespace

TEST_CASE("RK4 propagation agrees with the adaptive simulator", "[kinodynamic]") {
  const Map map = testMap("tiny.json");
  const KinodynamicModel model(map, 0.005);
  PlanarState start;
  start << 0.5, 0.1, 0.3, 0.4, -0.2, 0.3;
  const Vec3 U(12, -20, 5);
  const double duration = 0.5;
  const PlanarState rk4 = model.propagate(start, U, duration);

  SimState initial = SimState::Zero();
  initial.head<6>() = start;
  SimulationOptions options;
  options.t_end = duration;
  options.sample_interval = duration;
  const SimulationResult sim = simulate(*map.vehicle, initial, 0, constantControl(U), {}, options);
  const PlanarState reference = planar(sim.states.back());
  INFO("rk4 " << rk4.transpose() << "\nref " << reference.transpose());
  REQUIRE((rk4 - reference).cwiseAbs().maxCoeff() < 1e-9);

  // Fourth order: halving the sub-step divides the error by about 16.
  const double coarse =
      (KinodynamicModel(map, 0.1).propagate(start, U, duration) - reference).norm();
  const double fine =
      (KinodynamicModel(map, 0.05).propagate(start, U, duration) - reference).norm();
  INFO("coarse " << coarse << " fine " << fine);
  REQUIRE(coarse / fine > 10);
  REQUIRE(coarse / fine < 24);
}

TEST_CASE("propagation margins are the minimum over the start and every sub-step",
          "[kinodynamic]") {
  const Map map = testMap("high_margin.json");  // ε = 6 N, μ = 1
  const KinodynamicSlack slack;
  const KinodynamicModel model(map, 0.005, slack);
  const ReactionCondition reaction(*map.vehicle, map.limits.reaction_margin);
  const NoSlipCondition no_slip(*map.vehicle, *map.limits.friction);
  const ClearanceCondition clearance = clearanceCondition(map);
  PlanarState start;
  start << 1.0, 0.2, 0.0, 0.8, 0.3, 0.4;
  const Vec3 U(20, -15, 8);
  const double duration = 0.23;  // not a multiple of the sub-step: 47 equal steps
  MotionMargins margins;
  const PlanarState end = model.propagate(start, U, duration, &margins);

  // Brute force: the same instants from the adaptive simulator, each constraint evaluated directly.
  SimState initial = SimState::Zero();
  initial.head<6>() = start;
  SimulationOptions options;
  options.t_end = duration;
  options.sample_interval = duration / 47;
  const SimulationResult sim = simulate(*map.vehicle, initial, 0, constantControl(U), {}, options);
  REQUIRE(sim.states.size() == 48);
  double min_reaction = 1e9, min_friction = 1e9, min_clearance = 1e9;
  for (const SimState& s : sim.states) {
    const Vec3 v = s.segment<3>(3);
    min_reaction = std::min(min_reaction, reaction.minValue(v, U));
    min_friction = std::min(min_friction, no_slip.minValue(v, U));
    min_clearance = std::min(min_clearance, clearance.value(s.head<2>()).value);
  }
  CHECK(margins.reaction == Approx(min_reaction - slack.reaction).margin(1e-7));
  CHECK(margins.friction == Approx(min_friction - slack.friction).margin(1e-7));
  CHECK(margins.clearance == Approx(min_clearance - slack.clearance).margin(1e-9));
  CHECK((end - planar(sim.states.back())).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("the admissible polytope is exactly the set of admissible voltages", "[kinodynamic]") {
  const Map map = testMap("high_margin.json");
  const KinodynamicSlack slack;
  const KinodynamicModel model(map, 0.005, slack);
  const ReactionCondition reaction(*map.vehicle, map.limits.reaction_margin);
  const NoSlipCondition no_slip(*map.vehicle, *map.limits.friction);
  StdUniform rng(7);
  int inside = 0, outside = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vec3 v(2 * rng.uniform01() - 1, 2 * rng.uniform01() - 1, 2 * rng.uniform01() - 1);
    Vec3 U;
    for (int i = 0; i < 3; ++i) U(i) = 50 * (2 * rng.uniform01() - 1);  // beyond the 40 V box too
    const bool admissible = reaction.minValue(v, U) >= slack.reaction &&
                            no_slip.minValue(v, U) >= slack.friction &&
                            U.cwiseAbs().maxCoeff() <= map.limits.voltage;
    const ControlPolytope polytope = model.admissibleControls(v);
    const double s = polytope.slack(U);
    if (std::abs(s) < 1e-9) continue;  // on the boundary: either answer is right
    REQUIRE(polytope.contains(U) == admissible);
    (admissible ? inside : outside)++;
  }
  // Both kinds occur, so the comparison means something.
  REQUIRE(inside > 1000);
  REQUIRE(outside > 1000);
}

TEST_CASE("admissible control samples are admissible and cover the polytope", "[kinodynamic]") {
  const Map map = testMap("high_margin.json");
  const KinodynamicModel model(map, 0.005);
  StdUniform rng(11);
  const Vec3 rest = Vec3::Zero();
  const ControlPolytope polytope = model.admissibleControls(rest);
  // At rest the polytope is symmetric about 0 (N is even in ΔU only through |·|), so uniform
  // samples have mean ≈ 0, and they reach close to every admissible box corner direction.
  Vec3 sum = Vec3::Zero();
  Vec3 extreme = Vec3::Zero();
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    Vec3 U;
    REQUIRE(sampleAdmissibleControl(polytope, rng, U));
    REQUIRE(polytope.contains(U));
    sum += U;
    extreme = extreme.cwiseMax(U.cwiseAbs());
  }
  CHECK((sum / n).cwiseAbs().maxCoeff() < 0.5);  // V; the box is ±40 V
  CHECK(extreme.minCoeff() > 0.9 * map.limits.voltage);

  // A state where box rejection almost never succeeds (≈ 2·10⁻⁴ of the box is admissible at
  // this speed and spin with μ = 1): the hit-and-run fallback still returns admissible voltages,
  // and they are spread out, not one point.
  const Vec3 fast(4.5, 0.0, 3.0);
  const ControlPolytope thin = model.admissibleControls(fast);
  Vec3 previous = Vec3::Constant(1e9);
  int moved = 0;
  for (int k = 0; k < 2000; ++k) {
    Vec3 U;
    REQUIRE(sampleAdmissibleControl(thin, rng, U));
    REQUIRE(thin.contains(U));
    if ((U - previous).norm() > 1e-3) ++moved;
    previous = U;
  }
  CHECK(moved > 1900);

  ControlPolytope empty = polytope;
  empty.offsets(0) = 1e6;  // c_1ᵀU ≥ 10⁶ N: impossible within the box
  Vec3 U;
  CHECK_FALSE(sampleAdmissibleControl(empty, rng, U));
  CHECK_FALSE(findAdmissibleControl(empty, U));
}

TEST_CASE("an admissible control is found exactly when the exact LP says one exists",
          "[kinodynamic]") {
  const Map map = testMap("high_margin.json");
  const KinodynamicModel model(map, 0.005);
  StdUniform rng(5);
  int feasible = 0, infeasible = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Vec3 v(12 * rng.uniform01() - 6, 12 * rng.uniform01() - 6, 12 * rng.uniform01() - 6);
    const ControlPolytope p = model.admissibleControls(v);
    // max over the box of min_r (G_r U − h_r), by enumerating the LP's vertices (map_io).
    const double lp = bestWorstMarginInVoltageBox(p.normals.topRows(p.rows),
                                                  -p.offsets.head(p.rows), p.voltage_limit);
    if (std::abs(lp) < 1e-3) continue;  // borderline: a sliver, either answer is acceptable
    Vec3 U;
    const bool found = findAdmissibleControl(p, U);
    INFO("v = " << v.transpose() << ", LP margin " << lp);
    REQUIRE(found == (lp > 0));
    if (found) REQUIRE(p.contains(U));
    (found ? feasible : infeasible)++;
  }
  REQUIRE(feasible > 100);
  REQUIRE(infeasible > 100);
}

TEST_CASE("goal errors wrap the heading and use |(v1, v2)| and |theta_dot|", "[kinodynamic]") {
  const Map map = testMap("tiny.json");
  PlanarState s;
  s << 2.03, -0.04, 2 * M_PI - 0.1, 0.06, 0.08, 0.5 * map.vehicle->lambda();
  const GoalError e = goalError(*map.vehicle, map.goal, s);
  CHECK(e.position == Approx(0.05));
  CHECK(e.theta == Approx(0.1));
  CHECK(e.speed == Approx(0.1));
  CHECK(e.yaw_rate == Approx(0.5));
  GoalTolerance tol;
  tol.yaw_rate = 0.6;
  CHECK(goalSatisfied(e, tol, true));
  tol.yaw_rate = 0.4;
  CHECK_FALSE(goalSatisfied(e, tol, true));
  CHECK(goalSatisfied(e, tol, false));  // a non-stop goal ignores the speeds
  CHECK(angleDistance(M_PI - 0.05, -M_PI + 0.05) == Approx(0.1));
}

TEST_CASE("the steering control produces the least-squares acceleration", "[kinodynamic]") {
  const Map map = testMap("tiny.json");
  const KinodynamicModel model(map, 0.001);
  PlanarState from, to;
  from << 0.7, -0.2, 0.6, 0.4, -0.3, 0.5;
  to << 1.9, 0.3, -0.4, 0.1, 0.2, -0.1;
  const double T = 0.4;
  const Vec3 U = model.steeringControl(from, to, T);
  // The world-frame acceleration under U, by differentiating a short simulation (independent of
  // the formula's frame change), against argmin_a |e_p + ½T²a|² + |T(e_v + T a)|².
  const double h = 1e-5;
  const PlanarState later = model.propagate(from, U, h);
  const Vec3 rate0 = poseRate(*map.vehicle, from(2), from.tail<3>());
  const Vec3 rate1 = poseRate(*map.vehicle, later(2), later.tail<3>());
  const Vec3 accel = (rate1 - rate0) / h;
  const Vec3 target_rate = poseRate(*map.vehicle, to(2), to.tail<3>());
  auto cost = [&](const Vec3& a) {
    Vec3 e_p = from.head<3>() + rate0 * T + 0.5 * T * T * a - to.head<3>();
    e_p(2) = std::remainder(e_p(2), 2 * M_PI);
    const Vec3 e_v = T * (rate0 + T * a - target_rate);
    return e_p.squaredNorm() + e_v.squaredNorm();
  };
  const double best = cost(accel);
  for (int i = 0; i < 3; ++i)
    for (double step : {-0.05, 0.05}) {
      Vec3 a = accel;
      a(i) += step;
      CHECK(cost(a) > best);
    }
  // The gradient vanishes at the optimum (to the finite-difference accuracy of `accel`).
  for (int i = 0; i < 3; ++i) {
    Vec3 a = accel, b = accel;
    a(i) += 1e-4;
    b(i) -= 1e-4;
    CHECK(std::abs(cost(a) - cost(b)) / 2e-4 < 1e-3);
  }
}

TEST_CASE("clamping into the polytope stays on the segment from its centroid", "[kinodynamic]") {
  const Map map = testMap("high_margin.json");
  const KinodynamicModel model(map, 0.005);
  const ControlPolytope p = model.admissibleControls(Vec3(1.0, -0.5, 1.2));
  Vec3 centroid;
  REQUIRE(findAdmissibleControl(p, centroid));
  StdUniform rng(3);
  for (int k = 0; k < 2000; ++k) {
    Vec3 U;
    for (int i = 0; i < 3; ++i) U(i) = 120 * (2 * rng.uniform01() - 1);
    Vec3 c;
    REQUIRE(clampToPolytope(p, U, c));
    REQUIRE(p.contains(c));
    if (p.contains(U)) {
      REQUIRE(c == U);
      continue;
    }
    // On the segment, and just inside its exit point: a little further is outside.
    const Vec3 d = (U - centroid).normalized();
    REQUIRE(((c - centroid) - (c - centroid).dot(d) * d).norm() < 1e-9);
    REQUIRE_FALSE(p.contains(c + 1e-3 * d));
  }
}
