// The best of several routes (docs/planning.md §1.2): homotopy signatures, the choice among the
// candidates, and determinism over the number of refinement threads.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/planner/homotopy.hpp"
#include "omniplan/planner/plan.hpp"
#include "omniplan/planner/plan_summary.hpp"

using namespace omniplan;
using Eigen::Vector2d;

namespace {

// Inside a triangle by the signs of its three edge functions (the test's second way).
int triangleWinding(const Vector2d& a, const Vector2d& b, const Vector2d& c, const Vector2d& p) {
  auto side = [](const Vector2d& u, const Vector2d& v, const Vector2d& q) {
    return (v - u).x() * (q - u).y() - (v - u).y() * (q - u).x();
  };
  const double s1 = side(a, b, p), s2 = side(b, c, p), s3 = side(c, a, p);
  if (s1 > 0 && s2 > 0 && s3 > 0) return 1;   // counterclockwise triangle around p
  if (s1 < 0 && s2 < 0 && s3 < 0) return -1;  // clockwise
  return 0;
}

const Map& postMap() {
  static const Map map = loadMap(std::string(OMNIPLAN_TEST_DATA_DIR) + "/pipeline/tiny_post.json");
  return map;
}

// Three routes on the post map, K = 30: seconds.
PlanOptions postOptions(int jobs) {
  PlanOptions o;
  o.seed = 1;
  o.time_limit = 600;  // SST ends on its own improvement budget long before this
  o.refine_time_limit = 600;
  o.intervals = 30;
  o.routes = 3;
  o.jobs = jobs;
  o.geometric_routes = 0;  // the searches' candidates only (test_geometric_routes.cpp: the others)
  return o;
}

RouteCandidate refinedCandidate(int index, double duration, bool verified) {
  RouteCandidate c;
  c.index = index;
  c.search.status = KinodynamicStatus::kSolved;
  c.search.trajectory.t = {0, 2 * duration};
  c.search_verification.emplace();
  c.search_verification->passed = true;
  c.refinement.emplace();
  c.refinement->status = verified ? RefinementStatus::kVerified : RefinementStatus::kNotVerified;
  c.refinement->verification.passed = verified;
  c.refinement->trajectory.t = {0, duration};
  return c;
}

}  // namespace

TEST_CASE("homotopy: the side of an obstacle a route passes, against a hand count",
          "[pipeline][routes]") {
  const Vector2d start(0, 0), goal(4, 0);
  const std::vector<Vector2d> above = {start, {2, 1}, goal}, below = {start, {2, -1}, goal};
  // An obstacle above the straight line: passing above it encloses it clockwise, below not.
  CHECK(windingNumber(above, {2, 0.5}) == -1);
  CHECK(windingNumber(below, {2, 0.5}) == 0);
  // Below the line: the other way round.
  CHECK(windingNumber(above, {2, -0.5}) == 0);
  CHECK(windingNumber(below, {2, -0.5}) == 1);
  // On the straight line itself the two sides still differ by one.
  CHECK(std::abs(windingNumber(above, {2, 0}) - windingNumber(below, {2, 0})) == 1);
  // Far away: no route encloses it; a loop round the obstacle counts once more.
  CHECK(windingNumber(above, {2, 5}) == 0);
  const std::vector<Vector2d> loop = {start, {2, -1}, {3, 0}, {2, 1}, {1, 0}, {2, -1.5}, goal};
  CHECK(windingNumber(loop, {2, 0}) - windingNumber(below, {2, 0}) == 1);
  CHECK(windingNumber({start}, {2, 0}) == 0);

  // Only the obstacles wound round, by index; "0" for none; "" without obstacles.
  CHECK(homotopySignature(above, {{2, 0.5}, {2, -0.5}, {9, 9}}) == "-1@0");
  CHECK(homotopySignature(below, {{2, 0.5}, {2, -0.5}, {9, 9}}) == "+1@1");
  // The loop winds twice round (2, −0.2), once round (2, 0.5) (counted by hand on a sketch).
  CHECK(homotopySignature(loop, {{9, 9}, {2, -0.2}, {2, 0.5}}) == "+2@1 +1@2");
  CHECK(homotopySignature(above, {{9, 9}, {2, -0.5}}) == "0");
  CHECK(homotopySignature(below, {}).empty());
}

namespace {

// The entries of a signature back as winding numbers per obstacle (0 where none is listed).
std::vector<int> parseSignature(const std::string& signature, std::size_t obstacles) {
  std::vector<int> windings(obstacles, 0);
  if (signature == "0") return windings;
  std::size_t at = 0;
  long previous = -1;
  while (at < signature.size()) {
    std::size_t end = signature.find(' ', at);
    if (end == std::string::npos) end = signature.size();
    const std::string entry = signature.substr(at, end - at);
    const std::size_t mark = entry.find('@');
    REQUIRE(mark != std::string::npos);
    REQUIRE((entry[0] == '+' || entry[0] == '-'));
    const long index = std::stol(entry.substr(mark + 1));
    CHECK(index > previous);  // ascending, each obstacle once
    previous = index;
    REQUIRE(index < static_cast<long>(obstacles));
    windings[static_cast<std::size_t>(index)] = std::stoi(entry.substr(0, mark));
    CHECK(windings[static_cast<std::size_t>(index)] != 0);
    at = end + 1;
  }
  return windings;
}

}  // namespace

TEST_CASE("homotopy: signatures of random routes list exactly the non-zero winding numbers",
          "[pipeline][routes]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coordinate(-3, 3);
  std::set<std::string> seen;
  for (int k = 0; k < 300; ++k) {
    std::vector<Vector2d> route, centres;
    for (int j = 0; j < 6; ++j) route.emplace_back(coordinate(rng), coordinate(rng));
    for (int j = 0; j < 12; ++j) centres.emplace_back(coordinate(rng), coordinate(rng));
    const std::string signature = homotopySignature(route, centres);
    seen.insert(signature);
    const std::vector<int> windings = parseSignature(signature, centres.size());
    for (std::size_t j = 0; j < centres.size(); ++j)
      CHECK(windings[j] == windingNumber(route, centres[j]));
    CHECK((signature == "0") ==
          std::all_of(windings.begin(), windings.end(), [](int w) { return w == 0; }));
  }
  CHECK(seen.count("0") == 1);
  CHECK(seen.size() > 50);  // the random routes do wind round different obstacles
}

TEST_CASE("homotopy: the short form of long signatures is the count and a stable hash",
          "[pipeline][routes]") {
  // Up to six entries a signature is its own short form.
  CHECK(shortSignature("").empty());
  CHECK(shortSignature("0") == "0");
  CHECK(shortSignature("+1@3 -1@17") == "+1@3 -1@17");
  const std::string six = "+1@0 +1@1 +1@2 +1@3 +1@4 +1@5";
  CHECK(shortSignature(six) == six);
  CHECK(shortSignature(six, 5) != six);
  // Seven: the hash is 32-bit FNV-1a of the text, xor-folded to 24 bits (computed separately).
  CHECK(shortSignature(six + " +1@6") == "7 obstacles #29e0f4");
  CHECK(shortSignature("+1@1 +1@2 +1@3 +1@4 +1@5 +1@6 +1@7") == "7 obstacles #7a226c");
  // A 209-obstacle route winding round all of them stays short.
  std::string long_signature;
  for (int j = 0; j < 209; ++j)
    long_signature += (j ? " " : "") + std::string("-1@") + std::to_string(j);
  CHECK(shortSignature(long_signature).rfind("209 obstacles #", 0) == 0);
  CHECK(shortSignature(long_signature).size() == std::string("209 obstacles #").size() + 6);
}

TEST_CASE("homotopy: winding numbers of random triangles, against the edge-sign test",
          "[pipeline][routes]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-1, 1);
  int inside = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vector2d a(coordinate(rng), coordinate(rng)), b(coordinate(rng), coordinate(rng)),
        c(coordinate(rng), coordinate(rng)), p(coordinate(rng), coordinate(rng));
    // The route a → b → c closes by c → a: the triangle.
    const int expected = triangleWinding(a, b, c, p);
    INFO("case " << k);
    CHECK(windingNumber({a, b, c}, p) == expected);
    inside += expected != 0;
  }
  CHECK(inside > 100);  // both outcomes were exercised
}

TEST_CASE("homotopy: obstacle centres of circles, boxes and polygons", "[pipeline][routes]") {
  Map map;
  map.circles.push_back({Vector2d(1, 2), 0.5});
  map.boxes.push_back({Vector2d(0, 0), Vector2d(2, 4)});
  map.polygons.push_back({{Vector2d(0, 0), Vector2d(3, 0), Vector2d(0, 3)}});
  const std::vector<Vector2d> centres = obstacleCentres(map);
  REQUIRE(centres.size() == 3);
  CHECK(centres[0] == Vector2d(1, 2));
  CHECK(centres[1] == Vector2d(1, 2));
  CHECK(centres[2] == Vector2d(1, 1));
}

TEST_CASE("bestCandidate: the fastest verified refinement, never a failed one",
          "[pipeline][routes]") {
  std::vector<RouteCandidate> candidates = {
      refinedCandidate(0, 5.0, true), refinedCandidate(1, 3.0, false),  // fastest, failed
      refinedCandidate(2, 4.0, true), refinedCandidate(3, 4.0, true)};  // ties with 2
  CHECK(bestCandidate(candidates) == 2);
  candidates[2].refinement->verification.passed = false;  // success without a pass: not kept
  candidates[2].refinement->status = RefinementStatus::kNotVerified;
  CHECK(bestCandidate(candidates) == 3);
  // No verified refinement: the fastest search trajectory that passed its verification.
  for (RouteCandidate& c : candidates) c.refinement->status = RefinementStatus::kNotVerified;
  candidates[0].search.trajectory.t = {0, 1.0};
  candidates[0].search_verification->passed = false;
  CHECK(bestCandidate(candidates) == 1);  // 2 × 3.0 s
  candidates[1].search_verification->passed = false;
  CHECK(bestCandidate(candidates) == 2);  // 2 × 4.0 s, ahead of 3 by its index
  for (RouteCandidate& c : candidates) c.search_verification->passed = false;
  CHECK(bestCandidate(candidates) == -1);
  CHECK(bestCandidate({}) == -1);
}

TEST_CASE("best of several routes: jobs 1 and 2 choose the same, the fastest verified",
          "[pipeline][routes]") {
  const PlanResult serial = planTrajectory(postMap(), postOptions(1));
  const PlanResult parallel = planTrajectory(postMap(), postOptions(2));
  REQUIRE(serial.status == PlanStatus::kVerified);
  REQUIRE(serial.candidates.size() == 3);
  REQUIRE(parallel.candidates.size() == 3);
  std::set<std::string> classes;
  int refined = 0;
  for (const RouteCandidate& c : serial.candidates) {
    REQUIRE(c.search.status == KinodynamicStatus::kSolved);
    REQUIRE_FALSE(c.search.stopped_by_time_limit);
    CHECK(c.seed == 1 + static_cast<unsigned long>(c.index));
    CHECK(c.search.trajectory.seed == c.seed);
    const auto& twin = parallel.candidates[static_cast<std::size_t>(c.index)];
    CHECK(twin.signature == c.signature);
    CHECK(twin.refined() == c.refined());
    if (c.refined())
      CHECK(twin.refinement->trajectory.controls == c.refinement->trajectory.controls);
    // The first of each class is refined, the others name it.
    if (classes.insert(c.signature).second) {
      CHECK(c.same_class_as == -1);
      CHECK(c.refinement);
      refined += c.refinement ? 1 : 0;
    } else {
      CHECK(c.same_class_as >= 0);
      CHECK_FALSE(c.refinement);
    }
  }
  CHECK(refined >= 1);
  CHECK(parallel.chosen == serial.chosen);
  CHECK(parallel.trajectory.controls == serial.trajectory.controls);
  CHECK(parallel.trajectory.duration() == serial.trajectory.duration());
  // The chosen one is the fastest verified refinement, and it is the result.
  REQUIRE(serial.chosen >= 0);
  const RouteCandidate& chosen = serial.candidates[static_cast<std::size_t>(serial.chosen)];
  CHECK(chosen.chosen);
  REQUIRE(chosen.refined());
  for (const RouteCandidate& c : serial.candidates)
    if (c.refined())
      CHECK(c.refinement->trajectory.duration() >= chosen.refinement->trajectory.duration());
  CHECK(serial.trajectory.duration() == chosen.refinement->trajectory.duration());
  CHECK(serial.trajectory.seed == chosen.seed);
  CHECK(serial.search.trajectory.controls == chosen.search.trajectory.controls);

  // routes = 1 is the single search of seed 1 (today's pipeline), candidate 0 of the three.
  PlanOptions one = postOptions(1);
  one.routes = 1;
  const PlanResult single = planTrajectory(postMap(), one);
  REQUIRE(single.candidates.size() == 1);
  CHECK(single.search.trajectory.controls == serial.candidates[0].search.trajectory.controls);
  if (serial.candidates[0].refined())
    CHECK(single.trajectory.controls == serial.candidates[0].refinement->trajectory.controls);

  // The summary lists every candidate, and its reader reads them back.
  const PlanSummary s = readPlanSummary(toJson(serial, postOptions(1), {}));
  REQUIRE(s.candidates.size() == 3);
  CHECK(s.chosen == serial.chosen);
  for (const CandidateSummary& c : s.candidates) {
    const RouteCandidate& r = serial.candidates[static_cast<std::size_t>(c.index)];
    CHECK(c.seed == r.seed);
    CHECK(c.signature == r.signature);
    CHECK(c.chosen == r.chosen);
    CHECK(c.verified == r.refined());
    CHECK(c.failure.empty() == r.refined());
    if (r.refined()) CHECK(c.refined_duration == r.refinement->trajectory.duration());
  }
}

TEST_CASE("best of several routes: bad --routes and --jobs are refused", "[pipeline][routes]") {
  PlanOptions o;
  o.routes = 0;
  CHECK_THROWS_WITH(validate(o), "routes: must be at least 1");
  o.routes = 2;
  o.jobs = -1;
  CHECK_THROWS_WITH(validate(o), "jobs: must be 0 (one per core) or more");
}

TEST_CASE("route searches: plan's improvement budget is the search's, the same for every seed",
          "[pipeline][routes]") {
  // The default stops each search at its first solution: the search plan runs for candidate k is
  // planKinodynamic with seed + k and no improvement phase, and it ends on the iteration after
  // the one that found the first solution.
  PlanOptions o = postOptions(1);
  o.routes = 2;
  o.refine_time_limit = 600;
  REQUIRE(o.improvement_iterations == 0);
  const PlanResult r = planTrajectory(postMap(), o);
  REQUIRE(r.candidates.size() == 2);
  for (const RouteCandidate& c : r.candidates) {
    REQUIRE(c.search.status == KinodynamicStatus::kSolved);
    CHECK(c.search.iterations == c.search.first_solution_iteration + 1);
    KinodynamicOptions alone;
    alone.time_limit = o.time_limit;
    alone.seed = c.seed;
    alone.improvement_ratio = 0;
    alone.min_improvement_iterations = 0;
    const KinodynamicResult direct = planKinodynamic(postMap(), alone);
    CHECK(direct.trajectory.controls == c.search.trajectory.controls);
  }

  // −1: the search's own rule, max(20000, 1.0 × iterations to the first solution) more.
  PlanOptions own = o;
  own.routes = 1;
  own.refine = false;
  own.improvement_iterations = -1;
  const PlanResult improved = planTrajectory(postMap(), own);
  REQUIRE(improved.search.status == KinodynamicStatus::kSolved);
  const unsigned long first = improved.search.first_solution_iteration;
  CHECK(improved.search.iterations == first + std::max(20000ul, first));
  CHECK(improved.search.first_solution_iteration ==
        r.candidates[0].search.first_solution_iteration);
  CHECK(improved.search.trajectory.duration() <= r.candidates[0].search.trajectory.duration());

  PlanOptions bad;
  bad.improvement_iterations = -2;
  CHECK_THROWS_WITH(validate(bad),
                    "improvement_iterations: must be -1 (the search's own rule) or more");
}
