// Candidates from a visibility graph (docs/planning.md §1.3): clearance, distinct classes, the
// shortest way round a circle against its closed form, and plan with them.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <set>
#include <string>

#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/planner/geometric_routes.hpp"
#include "omniplan/planner/homotopy.hpp"
#include "omniplan/planner/plan.hpp"
#include "omniplan/planner/plan_summary.hpp"

using namespace omniplan;
using Eigen::Vector2d;

namespace {

const Map& postMap() {
  static const Map map = loadMap(std::string(OMNIPLAN_TEST_DATA_DIR) + "/pipeline/tiny_post.json");
  return map;
}

// The least clearance value along a–b, sampled every 0.5 mm (the test's second way).
double sampledClearance(const ClearanceCondition& condition, const Vector2d& a, const Vector2d& b) {
  const int samples = std::max(2, static_cast<int>(std::ceil((b - a).norm() / 5e-4)) + 1);
  double least = std::numeric_limits<double>::infinity();
  for (int k = 0; k < samples; ++k)
    least = std::min(least, condition.value(a + (b - a) * (double(k) / (samples - 1))).value);
  return least;
}

// The shortest path from two points at distance d from a disc's centre, on opposite sides, round
// the disc of radius r: two tangents and the arc between them.
double roundDisc(double d, double r) {
  return 2 * std::sqrt(d * d - r * r) + r * (kPi - 2 * std::acos(r / d));
}

// plan on the post map at K = 30 with generous limits: seconds.
PlanOptions postPlanOptions(int jobs) {
  PlanOptions o;
  o.seed = 1;
  o.time_limit = 600;
  o.refine_time_limit = 600;
  o.intervals = 30;
  o.jobs = jobs;
  return o;
}

}  // namespace

TEST_CASE("geometric routes: segmentClear agrees with dense sampling", "[pipeline][geometric]") {
  const Map map = loadMap(resolveMapFile("cluttered"));
  const ClearanceCondition condition = clearanceCondition(map);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(map.bounds_min.x(), map.bounds_max.x()),
      y(map.bounds_min.y(), map.bounds_max.y());
  int clear = 0, blocked = 0;
  for (int k = 0; k < 400; ++k) {
    const Vector2d a(x(rng), y(rng)), b = a + Vector2d(x(rng) - a.x(), y(rng) - a.y()) * 0.3;
    const double least = sampledClearance(condition, a, b);
    const bool ok = segmentClear(condition, a, b, 0.01);
    if (ok) CHECK(least >= 0.01);
    if (least >= 0.01 + 2e-3) CHECK(ok);
    (ok ? clear : blocked) += 1;
  }
  CHECK(clear > 20);  // both outcomes were exercised
  CHECK(blocked > 20);
}

TEST_CASE("geometric routes: round one post, both sides, against the closed form",
          "[pipeline][geometric]") {
  const Map& map = postMap();
  GeometricRouteOptions options;
  const std::vector<GeometricRoute> routes = geometricRoutes(map, options);
  REQUIRE(routes.size() == 2);  // left and right; going round twice is not a candidate
  const double footprint = clearanceCondition(map).footprintRadius();
  const double post = map.circles[0].radius + footprint;
  const double d = 0.75;  // start (0.5, 0) and goal (2, 0) about the post at (1.25, 0)
  // Every edge keeps edge_clearance, so a route is no shorter than the way round that disc; the
  // nodes lie on a 12-gon circumscribed about the disc of node_offset, so it is no longer than
  // the way round the 12-gon's circumscribed circle.
  for (const GeometricRoute& route : routes) {
    CHECK(route.length >= roundDisc(d, post + options.edge_clearance) - 1e-9);
    CHECK(route.length <=
          roundDisc(d, (post + options.node_offset) / std::cos(kPi / options.circle_sides)) + 1e-9);
    CHECK(route.points.front() == Vector2d(0.5, 0));
    CHECK(route.points.back() == Vector2d(2.0, 0));
  }
  CHECK(routes[0].length == Approx(routes[1].length).epsilon(1e-9));  // mirror images
  // The post's centre is on the straight line start → goal: one side counts 0, the other +1 (§3.2).
  CHECK(std::set<std::string>{routes[0].signature, routes[1].signature} ==
        std::set<std::string>{"+1@0", "0"});
  options.routes = 1;
  CHECK(geometricRoutes(map, options).size() == 1);
}

TEST_CASE("geometric routes: on every shipped map, clear, distinct, shortest first",
          "[pipeline][geometric]") {
  for (const char* name : {"open_field", "pillar", "slalom", "corridor", "cluttered", "hairpin"}) {
    INFO(name);
    const Map map = loadMap(resolveMapFile(name));
    const ClearanceCondition condition = clearanceCondition(map);
    const GeometricRouteOptions options;
    const std::vector<GeometricRoute> routes = geometricRoutes(map, options);
    REQUIRE(!routes.empty());
    CHECK(routes.size() <= static_cast<std::size_t>(options.routes));
    const Vector2d start(map.start.x, map.start.y), goal(map.goal.x, map.goal.y);
    std::set<std::string> signatures;
    for (const GeometricRoute& route : routes) {
      double length = 0;
      for (std::size_t k = 1; k < route.points.size(); ++k) {
        length += (route.points[k] - route.points[k - 1]).norm();
        CHECK(sampledClearance(condition, route.points[k - 1], route.points[k]) >=
              options.edge_clearance);
      }
      CHECK(length == Approx(route.length).epsilon(1e-12));
      CHECK(length >= (goal - start).norm());
      CHECK(length <= options.max_length_ratio * routes.front().length + 1e-12);
      CHECK(route.length >= routes.front().length);
      CHECK(route.signature == homotopySignature(route.points, obstacleCentres(map)));
      CHECK(signatures.insert(route.signature).second);
      const Trajectory t = geometricRouteTrajectory(map, route);
      CHECK(t.states.size() == route.points.size());
      CHECK(t.duration() == Approx(route.length));
      CHECK(t.states.front()(2) == map.start.theta);
      CHECK(t.states.back()(2) == Approx(map.goal.theta));
    }
  }
}

TEST_CASE("geometric routes: plan refines them beside the searches, the same for any jobs",
          "[pipeline][geometric][routes]") {
  PlanOptions o = postPlanOptions(1);
  o.searches_with_geometric = 2;  // the default is 1 (checked below)
  const PlanResult serial = planTrajectory(postMap(), o);
  o.jobs = 2;
  const PlanResult parallel = planTrajectory(postMap(), o);
  REQUIRE(serial.status == PlanStatus::kVerified);
  REQUIRE(serial.candidates.size() == 4);  // two searches, two visibility-graph routes
  CHECK(parallel.chosen == serial.chosen);
  CHECK(parallel.trajectory.controls == serial.trajectory.controls);
  for (const RouteCandidate& c : serial.candidates) {
    INFO(c.index);
    CHECK(c.geometric == (c.index >= 2));
    if (c.geometric) {
      CHECK(c.seed == 0);
      CHECK(c.search.status == KinodynamicStatus::kNoSolution);
      REQUIRE(c.refined());  // each geometric route is its own class, refined, verified
      CHECK(c.refinement->verification.passed);
    } else {
      REQUIRE(c.search.status == KinodynamicStatus::kSolved);
      // Both sides of the post are geometric classes: a search's route is in one of them.
      CHECK((c.same_class_as == 2 || c.same_class_as == 3));
      CHECK(serial.candidates[static_cast<std::size_t>(c.same_class_as)].signature == c.signature);
      CHECK_FALSE(c.refinement);
    }
  }
  // The result: the faster verified refinement, with a search's trajectory as its fallback.
  REQUIRE(serial.chosen >= 2);
  const RouteCandidate& chosen = serial.candidates[static_cast<std::size_t>(serial.chosen)];
  for (const RouteCandidate& c : serial.candidates)
    if (c.refined())
      CHECK(c.refinement->trajectory.duration() >= chosen.refinement->trajectory.duration());
  CHECK(serial.trajectory.planner == "visibility-graph");
  CHECK(serial.trajectory.stage == "refined");
  CHECK(serial.verification.passed);
  REQUIRE(serial.search_verification);
  CHECK(serial.search_verification->passed);
  CHECK(serial.search.status == KinodynamicStatus::kSolved);
  // The summary names each candidate's source.
  const PlanSummary s = readPlanSummary(toJson(serial, o, {}));
  REQUIRE(s.candidates.size() == 4);
  for (const CandidateSummary& c : s.candidates)
    CHECK(c.source == (c.index >= 2 ? "visibility-graph" : "ompl"));

  // By default one search beside the geometric routes, whatever --routes says.
  PlanOptions defaults = o;
  defaults.searches_with_geometric = PlanOptions{}.searches_with_geometric;
  defaults.routes = 4;
  defaults.jobs = 2;
  const PlanResult one = planTrajectory(postMap(), defaults);
  REQUIRE(one.candidates.size() == 3);
  CHECK_FALSE(one.candidates[0].geometric);
  CHECK(one.candidates[1].geometric);
  CHECK(one.chosen == serial.chosen - 1);  // the same geometric route, one index earlier
  CHECK(one.trajectory.controls == serial.trajectory.controls);

  PlanOptions bad;
  bad.searches_with_geometric = 0;
  CHECK_THROWS_WITH(validate(bad), "searches_with_geometric: must be at least 1");
  bad.searches_with_geometric = 1;
  bad.geometric_routes = -1;
  CHECK_THROWS_WITH(validate(bad), "geometric_routes: must be 0 (none) or more");
  bad.geometric_routes = 3;
  bad.screen_intervals = 1;
  CHECK_THROWS_WITH(validate(bad), "screen_intervals: must be 0 (no screening) or at least 2");
  bad.screen_intervals = 30;
  bad.coarse_intervals = 1;
  CHECK_THROWS_WITH(validate(bad), "coarse_intervals: must be 0 (no coarse start) or at least 2");
  bad.coarse_intervals = -3;
  CHECK_THROWS_WITH(validate(bad), "coarse_intervals: must be 0 (no coarse start) or at least 2");
  bad.coarse_intervals = 30;
  bad.screen_margin = -0.1;
  CHECK_THROWS_WITH(validate(bad), "screen_margin: must be a number >= 0");
}

TEST_CASE("geometric routes: a fallback search cut by its cap, the geometric refinement kept",
          "[pipeline][geometric][routes]") {
  PlanOptions o = postPlanOptions(1);
  o.geometric_search_iterations = 1;  // no search solves in one iteration
  const PlanResult serial = planTrajectory(postMap(), o);
  o.jobs = 2;
  const PlanResult parallel = planTrajectory(postMap(), o);
  REQUIRE(serial.status == PlanStatus::kVerified);
  REQUIRE(serial.candidates.size() == 3);
  const RouteCandidate& fallback = serial.candidates[0];
  CHECK(fallback.search.status == KinodynamicStatus::kNoSolution);
  CHECK(fallback.search.iterations == 1);
  CHECK(fallback.search_cap == 1);
  CHECK_FALSE(fallback.search.stopped_by_time_limit);
  CHECK(fallback.skipped == "no solution within the fallback search's 1 iterations");
  // The kept candidate is a verified geometric refinement, and everything says it is not OMPL's.
  REQUIRE(serial.chosen >= 1);
  const RouteCandidate& chosen = serial.candidates[static_cast<std::size_t>(serial.chosen)];
  CHECK(chosen.geometric);
  REQUIRE(chosen.refined());
  CHECK(serial.trajectory.stage == "refined");
  CHECK(serial.trajectory.planner == "visibility-graph");
  CHECK(serial.verification.passed);
  CHECK(serial.trajectory.controls == chosen.refinement->trajectory.controls);
  CHECK_FALSE(serial.search_verification);
  CHECK(serial.search.status == KinodynamicStatus::kNoSolution);
  CHECK(serial.warning.find("no OMPL search succeeded") != std::string::npos);
  CHECK(serial.warning.find("visibility-graph route") != std::string::npos);
  CHECK(parallel.chosen == serial.chosen);
  CHECK(parallel.trajectory.controls == serial.trajectory.controls);
  // The summary carries the trajectory and the warning; the planner block says no search solved.
  const nlohmann::json j = toJson(serial, o, {});
  CHECK(j.at("stage") == "refined");
  CHECK(j.at("planner").at("solved") == false);
  CHECK(j.at("warning") == serial.warning);
  const PlanSummary s = readPlanSummary(j);
  CHECK_FALSE(s.solved);
  CHECK(s.candidates[static_cast<std::size_t>(serial.chosen)].source == "visibility-graph");
  // And the files are written: the result is verified.
  CHECK(serial.status == PlanStatus::kVerified);
}

TEST_CASE("geometric routes: without a kept geometric refinement the capped search runs again",
          "[pipeline][geometric][routes]") {
  PlanOptions o = postPlanOptions(2);
  o.refine_time_limit = 1e-9;  // every refinement finds its budget used up: none is kept
  o.geometric_search_iterations = 1;
  const PlanResult r = planTrajectory(postMap(), o);
  REQUIRE(r.candidates.size() == 3);
  const RouteCandidate& again = r.candidates[0];
  CHECK(again.search_cap == 0);  // the second run had no cap of its own
  REQUIRE(again.search.status == KinodynamicStatus::kSolved);
  CHECK(again.search.iterations > 1);
  // It is exactly the search without the cap.
  PlanOptions uncapped = o;
  uncapped.geometric_search_iterations = 0;
  const PlanResult direct = planTrajectory(postMap(), uncapped);
  CHECK(direct.candidates[0].search.trajectory.controls == again.search.trajectory.controls);
  CHECK(r.status == PlanStatus::kVerified);  // the verified kinodynamic trajectory is kept
  CHECK(r.chosen == 0);
  CHECK(r.trajectory.stage == "kinodynamic");
  CHECK(r.trajectory.controls == again.search.trajectory.controls);
}

TEST_CASE("geometric routes: screening refines only the candidates within the margin",
          "[pipeline][geometric][routes]") {
  // The post just above the line: passing below is shorter and faster (1.56 against 1.80 s).
  const Map map = loadMap(std::string(OMNIPLAN_TEST_DATA_DIR) + "/pipeline/tiny_post_offset.json");
  PlanOptions o = postPlanOptions(2);
  REQUIRE(o.screen_intervals == PlanOptions{}.screen_intervals);
  const PlanResult screened = planTrajectory(map, o);
  o.jobs = 1;
  const PlanResult serial = planTrajectory(map, o);
  o.screen_intervals = 0;  // every candidate refined: the reference
  const PlanResult every = planTrajectory(map, o);
  REQUIRE(screened.status == PlanStatus::kVerified);
  REQUIRE(every.status == PlanStatus::kVerified);
  REQUIRE(screened.candidates.size() == 3);  // one search, two visibility-graph routes
  double least = std::numeric_limits<double>::infinity();
  for (const RouteCandidate& c : screened.candidates)
    if (c.screen_duration) least = std::min(least, *c.screen_duration);
  int skipped = 0;
  for (const RouteCandidate& c : screened.candidates) {
    INFO(c.index);
    if (!c.screened) {
      CHECK_FALSE(c.screen_duration);
      continue;
    }
    REQUIRE(c.screen_duration);
    const bool close = *c.screen_duration <= (1 + o.screen_margin) * least;
    CHECK(c.refinement.has_value() == close);  // one was refined, so the far ones were not
    if (!close) {
      CHECK(c.skipped.rfind("screened out: T ", 0) == 0);
      ++skipped;
    }
    // The reference refined it too, and the coarse T is near its refined one.
    const RouteCandidate& twin = every.candidates[static_cast<std::size_t>(c.index)];
    REQUIRE(twin.refined());
    CHECK(*c.screen_duration == Approx(twin.refinement->trajectory.duration()).epsilon(0.05));
    if (c.refinement)
      CHECK(c.refinement->trajectory.controls == twin.refinement->trajectory.controls);
  }
  CHECK(skipped == 1);  // the slower way round the post
  // The same answer as refining every candidate, and the same for any jobs.
  CHECK(screened.chosen == every.chosen);
  CHECK(screened.trajectory.controls == every.trajectory.controls);
  CHECK(serial.chosen == screened.chosen);
  CHECK(serial.trajectory.controls == screened.trajectory.controls);
  // The summary carries the coarse T.
  const nlohmann::json j = toJson(screened, o, {});
  for (const RouteCandidate& c : screened.candidates)
    CHECK(j.at("routes")
              .at("candidates")
              .at(static_cast<std::size_t>(c.index))
              .at("screen_duration") ==
          (c.screen_duration ? nlohmann::json(*c.screen_duration) : nlohmann::json()));
}
