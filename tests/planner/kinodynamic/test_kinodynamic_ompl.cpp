// The OMPL pieces: a propagation that violates a constraint is invalid for the planners' shared
// SpaceInformation; samplers, metric, objective and the k-d tree nearest neighbours.
#include <catch2/catch.hpp>
#include <random>

#include <ompl/base/ScopedState.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/control/PlannerData.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>

#include "kinodynamic_ompl.hpp"
#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/model.hpp"
#include "ompl_kd_nearest_neighbors.hpp"
#include "planner/kinodynamic/kinodynamic_fixtures.hpp"

using namespace omniplan;
namespace ko = omniplan::kinodynamic_ompl;
namespace ob = ompl::base;
namespace oc = ompl::control;
using test::makeState;
using test::setControl;

namespace {

Map testMap(const char* name) {
  return loadMap(std::string(OMNIPLAN_TEST_DATA_DIR) + "/kinodynamic/" + name);
}

PlanarState atRest(double x, double y) {
  PlanarState s;
  s << x, y, 0, 0, 0, 0;
  return s;
}

}  // namespace

TEST_CASE("a propagation violating N_i >= eps is invalid for every planner", "[kinodynamic]") {
  const Map map = testMap("high_margin.json");  // ε = 6 N, U_max = 40 V
  const ko::Problem p = ko::makeProblem(map, KinodynamicOptions{});
  const ReactionCondition reaction(*map.vehicle, map.limits.reaction_margin);
  ob::State* start = makeState(p, atRest(1.0, 0.0), {});
  ob::State* result = p.si->allocState();
  oc::Control* control = p.si->allocControl();

  // U1 − U2 = −60 V at rest: N_3 = m g/3 + k c1/√3 (U1 − U2) ≈ 9.81 − 8.6 < ε.
  const Vec3 tipping(-30, 30, 0);
  REQUIRE(reaction.value(Vec3::Zero(), tipping)(2) < 0);
  REQUIRE(reaction.value(Vec3::Zero(), tipping).head<2>().minCoeff() > 0);
  setControl(control, tipping);
  p.si->getStatePropagator()->propagate(start, control, 0.05, result);
  CHECK(ko::readMargins(result).reaction < 0);
  CHECK_FALSE(p.si->isValid(result));
  // The end state alone (no step behind it) would be valid: the margins carry the verdict.
  ob::State* alone = makeState(p, ko::readPlanar(result), {});
  CHECK(p.si->isValid(alone));
  // OMPL's propagateWhileValid, which every planner uses, accepts no step of it.
  CHECK(p.si->propagateWhileValid(start, control, 5, result) == 0);

  // A gentle control is accepted for all its steps.
  const Vec3 gentle(5, -5, 2);
  REQUIRE(reaction.minValue(Vec3::Zero(), gentle) > 1);
  setControl(control, gentle);
  CHECK(p.si->propagateWhileValid(start, control, 5, result) == 5);
  CHECK(p.si->isValid(result));
  CHECK(ko::elapsedTime(result) == Approx(5 * 0.05));

  p.si->freeState(alone);
  p.si->freeState(start);
  p.si->freeState(result);
  p.si->freeControl(control);
}

TEST_CASE("a step is invalid when only a sub-step violates, for reactions, friction and clearance",
          "[kinodynamic]") {
  // Low friction (μ = 0.5, ε = 1 N): a control that keeps N_i >= ε but needs |F_i| > μ N_i.
  Map map = testMap("high_margin.json");
  map.limits.reaction_margin = 1.0;
  map.limits.friction = 0.5;
  const ko::Problem p = ko::makeProblem(map, KinodynamicOptions{});
  oc::Control* control = p.si->allocControl();
  ob::State* start = makeState(p, atRest(1.0, 0.0), {});
  ob::State* result = p.si->allocState();
  const KinodynamicModel& model = *p.model;
  bool found_friction_only = false;
  std::mt19937 engine(3);
  std::uniform_real_distribution<double> uniform(-40, 40);
  for (int k = 0; k < 1000 && !found_friction_only; ++k) {
    const Vec3 U(uniform(engine), uniform(engine), uniform(engine));
    const MotionMargins m = model.margins(atRest(1.0, 0.0), U);
    if (m.reaction > 0.5 && m.friction < -0.5) {
      found_friction_only = true;
      setControl(control, U);
      CHECK(p.si->propagateWhileValid(start, control, 3, result) == 0);
    }
  }
  CHECK(found_friction_only);

  // Clearance between two sub-steps' ends of a fast state crossing a thin wall: the start and
  // the end of the step are clear, the sub-steps in between are not.
  Map walled = testMap("walled_goal.json");
  const ko::Problem q = ko::makeProblem(walled, KinodynamicOptions{});
  PlanarState fast;
  fast << 0.95, 0.0, 0.0, 9.0, 0.0, 0.0;  // 9 m/s towards the wall at x = 1.4 … 1.5
  ob::State* before = makeState(q, fast, {});
  REQUIRE(q.model->clearanceMargin(fast) > 0);
  oc::Control* coast = q.si->allocControl();
  setControl(coast, Vec3::Zero());
  ob::State* after = q.si->allocState();
  q.si->getStatePropagator()->propagate(before, coast, 0.1, after);
  const PlanarState end = ko::readPlanar(after);
  INFO("end x = " << end(0));
  REQUIRE(end(0) > 1.75);  // past the wall and its footprint
  REQUIRE(q.model->clearanceMargin(end) > 0);
  CHECK(ko::readMargins(after).clearance < 0);
  CHECK_FALSE(q.si->isValid(after));

  for (ob::State* s : {start, result}) p.si->freeState(s);
  for (ob::State* s : {before, after}) q.si->freeState(s);
  p.si->freeControl(control);
  q.si->freeControl(coast);
}

TEST_CASE("the state-aware control sampler draws only admissible voltages", "[kinodynamic]") {
  const Map map = testMap("high_margin.json");
  const ko::Problem p = ko::makeProblem(map, KinodynamicOptions{});
  oc::ControlSamplerPtr sampler = p.si->allocControlSampler();
  oc::Control* control = p.si->allocControl();
  oc::Control* previous = p.si->allocControl();
  PlanarState moving;
  moving << 1.0, 0.0, 0.3, 1.2, -0.4, 1.5;
  ob::State* state = makeState(p, moving, {});
  const ControlPolytope polytope = p.model->admissibleControls(moving.tail<3>());
  int blind_rejected = 0;
  for (int k = 0; k < 3000; ++k) {
    sampler->sample(control, state);
    const double* u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
    REQUIRE(polytope.contains(Vec3(u[0], u[1], u[2])));
    sampler->sampleNext(control, previous, state);  // KPIECE1's call
    REQUIRE(polytope.contains(Vec3(u[0], u[1], u[2])));
    sampler->sample(control);  // SST's call: no state, the box only
    REQUIRE(Vec3(u[0], u[1], u[2]).cwiseAbs().maxCoeff() <= map.limits.voltage);
    if (!polytope.contains(Vec3(u[0], u[1], u[2]))) ++blind_rejected;
  }
  // Without the state many voltages would violate here: the state-aware path matters.
  CHECK(blind_rejected > 1000);
  p.si->freeState(state);
  p.si->freeControl(control);
  p.si->freeControl(previous);
}

TEST_CASE("sampled states are valid where clear, and the bookkeeping is not in the metric",
          "[kinodynamic]") {
  const Map map = testMap("walled_goal.json");
  const ko::Problem p = ko::makeProblem(map, KinodynamicOptions{});
  ob::StateSamplerPtr sampler = p.si->allocStateSampler();
  ob::State* a = p.si->allocState();
  ob::State* b = p.si->allocState();
  int valid = 0;
  for (int k = 0; k < 2000; ++k) {
    sampler->sampleUniform(a);
    const PlanarState s = ko::readPlanar(a);
    REQUIRE(ko::readMargins(a).holds());
    REQUIRE(p.si->isValid(a) == (p.model->clearanceMargin(s) >= 0));
    valid += p.si->isValid(a);
  }
  CHECK(valid > 500);

  // The metric: |Δ(x, y)| + 0.5 |Δθ| (on the circle) + w |Δv|, bookkeeping ignored.
  PlanarState sa, sb;
  sa << 1.0, 0.2, 3.0, 0.1, 0.2, 0.3;
  sb << 1.3, 0.6, -3.0, 0.1, -0.2, 0.6;
  MotionMargins ma, mb;
  ma.reaction = 5;
  mb.reaction = -2;
  ko::writePlanar(a, sa);
  ko::writeMargins(a, ma);
  ko::setElapsedTime(a, 1.0);
  ko::writePlanar(b, sb);
  ko::writeMargins(b, mb);
  ko::setElapsedTime(b, 4.5);
  const double w = KinodynamicOptions{}.velocity_weight;
  const double expected = 0.5 + 0.5 * (2 * M_PI - 6.0) + w * 0.5;
  CHECK(p.si->distance(a, b) == Approx(expected));
  // OMPL's own compound SE(2) × R³ distance with the same weights agrees.
  auto reference = std::make_shared<ob::CompoundStateSpace>();
  reference->addSubspace(std::make_shared<ob::SE2StateSpace>(), 1.0);
  reference->addSubspace(std::make_shared<ob::RealVectorStateSpace>(3), w);
  reference->lock();
  ob::ScopedState<ob::CompoundStateSpace> ra(reference), rb(reference);
  for (auto [r, x] : {std::pair{&ra, sa}, std::pair{&rb, sb}}) {
    auto* pose = (*r)->as<ob::SE2StateSpace::StateType>(0);
    pose->setXY(x(0), x(1));
    pose->setYaw(x(2));
    for (int i = 0; i < 3; ++i)
      (*r)->as<ob::RealVectorStateSpace::StateType>(1)->values[i] = x(3 + i);
  }
  CHECK(p.si->distance(a, b) == Approx(reference->distance(ra.get(), rb.get())));

  // SST's cost is the elapsed time between two states.
  ko::DurationObjective objective(p.si);
  CHECK(objective.motionCost(a, b).value() == Approx(3.5));
  CHECK(objective.stateCost(a).value() == 0);
  p.si->freeState(a);
  p.si->freeState(b);
}

TEST_CASE("the goal accepts exactly the tolerances and samples inside them", "[kinodynamic]") {
  const Map map = testMap("tiny.json");
  KinodynamicOptions options;
  const ko::Problem p = ko::makeProblem(map, options);
  ob::State* s = p.si->allocState();
  const double scale = options.goal_tolerance_scale;
  for (int k = 0; k < 500; ++k) {
    p.goal->sampleGoal(s);
    REQUIRE(p.goal->isSatisfied(s));
    REQUIRE(p.si->isValid(s));
  }
  PlanarState at;
  at << map.goal.x + 0.99 * scale * map.goal.position_tolerance, map.goal.y, map.goal.theta, 0, 0,
      0;
  ko::writePlanar(s, at);
  CHECK(p.goal->isSatisfied(s));
  at(0) = map.goal.x + 1.01 * scale * map.goal.position_tolerance;
  ko::writePlanar(s, at);
  double distance = 0;
  CHECK_FALSE(p.goal->isSatisfied(s, &distance));
  CHECK(distance > 0);
  at(0) = map.goal.x;
  at(3) = 1.01 * scale * options.goal_speed_tolerance;  // moving: not at rest
  ko::writePlanar(s, at);
  CHECK_FALSE(p.goal->isSatisfied(s));
  at(3) = 0;
  at(5) = 1.01 * scale * options.goal_yaw_rate_tolerance * map.vehicle->lambda();  // spinning
  ko::writePlanar(s, at);
  CHECK_FALSE(p.goal->isSatisfied(s));
  p.si->freeState(s);
}

TEST_CASE("k-d tree nearest neighbours equal brute force under adds and removals",
          "[kinodynamic]") {
  using Key = PlanarState;
  std::vector<Key> keys;
  std::mt19937 engine(9);
  std::uniform_real_distribution<double> u(-1, 1);
  auto randomKey = [&] {
    Key k;
    k << 5 * u(engine), 3 * u(engine), M_PI * u(engine), 2 * u(engine), 2 * u(engine), u(engine);
    return k;
  };
  for (int i = 0; i < 3000; ++i) keys.push_back(randomKey());
  for (int i = 0; i < 50; ++i) keys.push_back(keys[i]);  // exact duplicates
  const ko::StateGeometry geometry{ko::StateMetric{0.5}};
  auto distance = [&](const int& a, const int& b) { return geometry.distance(keys[a], keys[b]); };
  KdNearestNeighbors<int, Key, ko::StateGeometry> kd([&](const int& i) { return keys[i]; },
                                                     geometry);
  ompl::NearestNeighborsLinear<int> linear;
  kd.setDistanceFunction(distance);
  linear.setDistanceFunction(distance);

  auto same = [&](const std::vector<int>& a, const std::vector<int>& b, int query) {
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i)  // equal distances may come in any order
      REQUIRE(distance(a[i], query) == Approx(distance(b[i], query)).epsilon(1e-12));
  };
  int next = 0;
  for (int round = 0; round < 40; ++round) {
    for (int i = 0; i < 70 && next < static_cast<int>(keys.size()) - 20; ++i) {
      kd.add(next);
      linear.add(next);
      ++next;
    }
    for (int r = 0; r < 15; ++r) {  // remove some, including ones inside built trees
      const int victim = static_cast<int>(engine() % next);
      REQUIRE(kd.remove(victim) == linear.remove(victim));
    }
    REQUIRE(kd.size() == linear.size());
    for (int q = 0; q < 10; ++q) {
      const int query = static_cast<int>(keys.size()) - 1 - q;  // never inserted
      std::vector<int> a, b;
      for (std::size_t k : {1u, 7u, 40u}) {
        kd.nearestK(query, k, a);
        linear.nearestK(query, k, b);
        same(a, b, query);
      }
      kd.nearestR(query, 1.2, a);
      linear.nearestR(query, 1.2, b);
      same(a, b, query);
      REQUIRE(distance(kd.nearest(query), query) == Approx(distance(linear.nearest(query), query)));
    }
  }
  std::vector<int> listed;
  kd.list(listed);
  CHECK(listed.size() == kd.size());
  // Lower bounds hold: the box bound never exceeds a distance to a point in the box.
  for (int t = 0; t < 2000; ++t) {
    const Key q = randomKey(), a = randomKey(), b = randomKey();
    const Key lo = a.cwiseMin(b), hi = a.cwiseMax(b);
    Key inside;
    for (int c = 0; c < 6; ++c) inside(c) = lo(c) + (hi(c) - lo(c)) * (0.5 + 0.5 * u(engine));
    REQUIRE(geometry.lowerBound(q, lo, hi) <= geometry.distance(q, inside) + 1e-12);
  }
}

TEST_CASE("the steering directed sampler returns a control, its steps and where they lead",
          "[kinodynamic]") {
  const Map map = testMap("high_margin.json");
  const ko::Problem p = ko::makeProblem(map, KinodynamicOptions{});
  oc::DirectedControlSamplerPtr sampler = p.si->allocDirectedControlSampler();
  oc::Control* control = p.si->allocControl();
  ob::State* source = makeState(p, atRest(1.0, 0.0), {});
  ob::State* dest = p.si->allocState();
  ob::State* replay = p.si->allocState();
  ob::StateSamplerPtr states = p.si->allocStateSampler();
  double closer = 0;
  const int trials = 300;
  for (int k = 0; k < trials; ++k) {
    states->sampleUniform(dest);
    ob::State* target = p.si->cloneState(dest);
    const unsigned steps = sampler->sampleTo(control, source, dest);
    REQUIRE(steps <= p.si->getMaxControlDuration());
    if (steps > 0) {
      // dest is where the control leads in `steps` steps, and every step on the way is valid.
      REQUIRE(p.si->propagateWhileValid(source, control, steps, replay) == steps);
      REQUIRE(p.si->distance(replay, dest) < 1e-12);
      const double* u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
      REQUIRE(p.model->admissibleControls(Vec3::Zero()).contains(Vec3(u[0], u[1], u[2])));
      closer += p.si->distance(dest, target) < p.si->distance(source, target);
    }
    p.si->freeState(target);
  }
  CHECK(closer > 0.8 * trials);  // it heads for the target
  for (ob::State* s : {source, dest, replay}) p.si->freeState(s);
  p.si->freeControl(control);
}

namespace {

// Counts the states the planners' shared validity checker refuses because the step behind them
// broke N_i >= eps at some sub-step (the checker itself is the problem's own).
class CountingChecker : public ob::StateValidityChecker {
 public:
  CountingChecker(const oc::SpaceInformationPtr& si, ob::StateValidityCheckerPtr inner)
      : ob::StateValidityChecker(si.get()), inner_(std::move(inner)) {}
  bool isValid(const ob::State* state) const override {
    const bool valid = inner_->isValid(state);
    if (!valid && ko::readMargins(state).reaction < 0) ++reaction_rejections;
    return valid;
  }
  mutable long reaction_rejections = 0;

 private:
  ob::StateValidityCheckerPtr inner_;
};

}  // namespace

// Every planner, on a map where many voltages of the box would tip the vehicle at rest: each
// edge of its whole search tree (not only the solution), replayed step by step with the
// reaction condition evaluated independently at every RK4 sub-step, keeps N_i >= eps.
TEST_CASE("no planner's tree holds a segment that violates N_i >= eps", "[kinodynamic]") {
  const Map map = testMap("high_margin.json");  // ε = 6 N, U_max = 40 V, μ = 1
  const ReactionCondition reaction(*map.vehicle, map.limits.reaction_margin);
  long replayed_total = 0;
  for (const std::string& name : kinodynamicPlannerNames()) {
    KinodynamicOptions options;
    options.planner = name;
    const ko::Problem p = ko::makeProblem(map, options);
    auto counting = std::make_shared<CountingChecker>(p.si, p.si->getStateValidityChecker());
    p.si->setStateValidityChecker(counting);
    const ob::PlannerPtr planner = ko::makePlanner(p, name, options);
    planner->solve(ob::IterationTerminationCondition(3000));

    oc::PlannerData data(p.si);
    planner->getPlannerData(data);
    const double step = p.si->getPropagationStepSize();
    const double substep = p.model->substep();
    long edges = 0, replayed = 0, substeps = 0;
    double worst = INFINITY;  // min over replayed sub-steps of min_i N_i − ε
    for (unsigned i = 0; i < data.numVertices(); ++i) {
      std::vector<unsigned> children;
      data.getEdges(i, children);
      for (unsigned j : children) {
        const auto& edge = static_cast<const oc::PlannerDataEdgeControl&>(data.getEdge(i, j));
        // PDST adds an edge from its root motion, which has no control, to the start of a
        // motion it split: no step was taken there.
        if (edge.getControl() == nullptr) continue;
        ++edges;
        const double* u = edge.getControl()->as<oc::RealVectorControlSpace::ControlType>()->values;
        const Vec3 U(u[0], u[1], u[2]);
        const long steps = std::lround(edge.getDuration() / step);
        PlanarState s = ko::readPlanar(data.getVertex(i).getState());
        double edge_worst = reaction.minValue(s.tail<3>(), U);
        for (long k = 0; k < steps; ++k) {
          const int n = static_cast<int>(std::ceil(step / substep - 1e-9));
          for (int q = 0; q < n; ++q) {
            s = p.model->propagate(s, U, step / n);
            edge_worst = std::min(edge_worst, reaction.minValue(s.tail<3>(), U));
            ++substeps;
          }
        }
        // Only where the replay reproduces the tree's child (PDST may re-parent split motions).
        const PlanarState child = ko::readPlanar(data.getVertex(j).getState());
        if ((s.head<2>() - child.head<2>()).norm() > 1e-6 ||
            (s.tail<3>() - child.tail<3>()).norm() > 1e-6)
          continue;
        ++replayed;
        worst = std::min(worst, edge_worst);
      }
    }
    INFO(name << ": " << data.numVertices() << " vertices, " << edges << " edges, " << replayed
              << " replayed (" << substeps << " sub-steps), min N_i - eps " << worst << " N, "
              << counting->reaction_rejections << " states refused for the reactions");
    CHECK(replayed >= 1);  // RRT and EST stop at their first solution, which may come early
    CHECK(replayed >= edges / 2);
    replayed_total += replayed;
    CHECK(worst >= 0.05 - 1e-6);  // the planner's slack: N_i − ε ≥ 0.05 N
    // The map is one where proposals do break the condition: the checker refused some.
    if (name == "SST") CHECK(counting->reaction_rejections > 0);
  }
  CHECK(replayed_total >= 500);
}
