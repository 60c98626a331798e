// The Hermite–Simpson transcription: every analytic derivative against finite differences
// (our own and Ipopt's derivative checker), and a small minimum-time solve replayed by RK4.
#include <unistd.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "collocation_problem.hpp"
#include "omniplan/constraints/motion_limits.hpp"
#include "omniplan/dynamics/model.hpp"
#include "test_collocation_support.hpp"
#include "test_support/uncertainty_box.hpp"

using namespace omniplan;

namespace {

Map testMap(bool with_friction) {
  return test::collocationTestMap(true, with_friction);
}
CollocationGuess straightGuess(const Map& map, int intervals, double duration) {
  return test::straightGuess(map, intervals, duration);
}

// The test map with every task row: a speed limit, a yaw-rate limit, a heading rule of `kind`
// (far from holding at the guess, so every term is active) and a keep-in square.
Map taskMap(HeadingRuleKind kind) {
  Map map = testMap(true);
  map.limits.motion.max_speed = 1.2;
  map.limits.motion.max_yaw_rate = 2.0;
  map.heading.kind = kind;
  map.heading.theta = 0.4;
  map.heading.target = Eigen::Vector2d(1.0, 2.0);
  map.heading.tolerance = 0.3;
  PolygonObstacle square;
  square.vertices = {{-10, -10}, {20, -10}, {20, 10}, {-10, 10}};
  map.keep_in = {square};
  return map;
}

CollocationSetup setupFor(const Map& map, int intervals, ReactionConstraintKind kind) {
  CollocationSetup setup;
  setup.interval_fractions.assign(intervals, 1.0 / intervals);
  setup.condition = kind;
  setup.goal_position_tolerance = 0.05;
  setup.goal_theta = map.goal.theta;
  setup.goal_theta_tolerance = 0.1;
  setup.control_rate_weight = 1e-3;  // large, so its derivatives are visible to the checks
  setup.clearance_margin = 0.01;
  setup.reaction_margin_extra = 0.01;
  return setup;
}

// A generic point near the guess: every trigonometric and bilinear term is nonzero.
std::vector<double> perturbed(const CollocationTranscription& problem,
                              const CollocationGuess& guess, unsigned seed) {
  std::vector<double> x = problem.pack(guess);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double& xi : x) xi += 0.1 * u(rng) * (1.0 + std::abs(xi) * 0.1);
  return x;
}

Eigen::MatrixXd denseJacobian(const CollocationTranscription& problem,
                              const std::vector<double>& x) {
  const int nnz = problem.jacobianNonzeros();
  std::vector<int> rows(nnz), cols(nnz);
  std::vector<double> values(nnz);
  problem.jacobianStructure(rows.data(), cols.data());
  problem.jacobianValues(x.data(), values.data());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(problem.constraints(), problem.variables());
  for (int i = 0; i < nnz; ++i) J(rows[i], cols[i]) += values[i];
  return J;
}

Eigen::VectorXd lagrangianGradient(const CollocationTranscription& problem,
                                   const std::vector<double>& x, double sigma,
                                   const Eigen::VectorXd& lambda) {
  Eigen::VectorXd grad(problem.variables());
  problem.objectiveGradient(x.data(), grad.data());
  return sigma * grad + denseJacobian(problem, x).transpose() * lambda;
}

// Clearance rows for some obstacles only: obstacle o at point p when p + o is even.
std::vector<std::vector<int>> alternatingObstacles(const Map& map, int points) {
  const int obstacles =
      static_cast<int>(map.circles.size() + map.boxes.size() + map.polygons.size());
  std::vector<std::vector<int>> selected(points);
  for (int p = 0; p < points; ++p)
    for (int o = 0; o < obstacles; ++o)
      if ((p + o) % 2 == 0) selected[p].push_back(o);
  return selected;
}

// The task map with two waypoints (the first: stop, facing 0.5; the second: its own tangent
// rule for the segment ending there) on a mesh of 5 intervals in 3 segments, not uniform.
Map waypointMap() {
  Map map = taskMap(HeadingRuleKind::kPointAt);
  // Filled in place: copying a waypoint with a disengaged optional heading trips GCC 12's
  // -Wmaybe-uninitialized under the sanitizers (a false positive, as in test_docs).
  map.waypoints.resize(2);
  MapWaypoint& first = map.waypoints[0];
  MapWaypoint& second = map.waypoints[1];
  first.x = 1.0;
  first.y = 0.3;
  first.theta = 0.5;
  first.stop = true;
  second.x = 2.0;
  second.y = -0.2;
  second.heading = HeadingRule{HeadingRuleKind::kTangent, 0, Eigen::Vector2d::Zero(), 0.3};
  return map;
}
void addSegments(const Map& map, CollocationSetup& setup) {
  setup.interval_fractions = {0.1, 0.25, 0.2, 0.3, 0.15};
  setup.interval_segments = {0, 0, 1, 1, 2};  // waypoint knots 2 and 4
  for (const MapWaypoint& w : map.waypoints) {
    CollocationSetup::WaypointKnot knot;
    knot.position = Eigen::Vector2d(w.x, w.y);
    knot.position_tolerance = 0.05;
    knot.fix_theta = w.theta.has_value();
    knot.theta = w.theta.value_or(0);
    knot.stop = w.stop;
    setup.waypoints.push_back(knot);
  }
}

void checkDerivatives(const Map& map, ReactionConstraintKind kind, bool some_obstacles = false) {
  const bool segments = !map.waypoints.empty();
  const int K = segments ? 5 : 3;
  CollocationSetup setup = setupFor(map, K, kind);
  if (segments) addSegments(map, setup);
  if (some_obstacles) setup.clearance_obstacles = alternatingObstacles(map, 2 * K + 1);
  const CollocationTranscription problem(map, setup);
  const CollocationGuess guess = straightGuess(map, K, 3.0);
  const std::vector<double> x = perturbed(problem, guess, 7);
  const int n = problem.variables(), m = problem.constraints();
  // two hulls (box, triangle); with segments two more durations
  REQUIRE(n == 9 * (K + 1) + 6 * K + 1 + 2 * (2 * K) + (segments ? 2 : 0));

  // Objective gradient and Jacobian by central differences.
  const Eigen::MatrixXd J = denseJacobian(problem, x);
  Eigen::VectorXd grad(n);
  problem.objectiveGradient(x.data(), grad.data());
  double worst_jac = 0, worst_grad = 0;
  for (int j = 0; j < n; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
    std::vector<double> xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    Eigen::VectorXd gp(m), gm(m);
    problem.constraintValues(xp.data(), gp.data());
    problem.constraintValues(xm.data(), gm.data());
    const Eigen::VectorXd fd = (gp - gm) / (2 * h);
    worst_jac = std::max(
        worst_jac,
        ((fd - J.col(j)).cwiseAbs().array() / (1.0 + J.col(j).cwiseAbs().array())).maxCoeff());
    const double fd_obj = (problem.objective(xp.data()) - problem.objective(xm.data())) / (2 * h);
    worst_grad = std::max(worst_grad, std::abs(fd_obj - grad(j)) / (1.0 + std::abs(grad(j))));
  }
  CHECK(worst_jac < 1e-6);
  CHECK(worst_grad < 1e-6);

  // Hessian of the Lagrangian against central differences of its gradient.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd lambda(m);
  for (int i = 0; i < m; ++i) lambda(i) = u(rng);
  const double sigma = 0.7;
  const int hnz = problem.hessianNonzeros();
  std::vector<int> hr(hnz), hc(hnz);
  std::vector<double> hv(hnz);
  problem.hessianStructure(hr.data(), hc.data());
  problem.hessianValues(x.data(), sigma, lambda.data(), hv.data());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < hnz; ++i) {
    REQUIRE(hr[i] >= hc[i]);  // lower triangle
    H(hr[i], hc[i]) += hv[i];
    if (hr[i] != hc[i]) H(hc[i], hr[i]) += hv[i];
  }
  double worst_hess = 0;
  for (int j = 0; j < n; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
    std::vector<double> xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    const Eigen::VectorXd fd = (lagrangianGradient(problem, xp, sigma, lambda) -
                                lagrangianGradient(problem, xm, sigma, lambda)) /
                               (2 * h);
    worst_hess = std::max(
        worst_hess,
        ((fd - H.col(j)).cwiseAbs().array() / (1.0 + H.col(j).cwiseAbs().array())).maxCoeff());
  }
  CHECK(worst_hess < 1e-5);
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("collocation: Jacobian and Hessian match finite differences", "[planner][collocation]") {
  SECTION("exact reactions, friction, all obstacle types") {
    checkDerivatives(testMap(true), ReactionConstraintKind::Exact);
  }
  SECTION("Theorem 2 ball, friction") {
    checkDerivatives(testMap(true), ReactionConstraintKind::Ball);
  }
  SECTION("exact reactions, no friction") {
    checkDerivatives(testMap(false), ReactionConstraintKind::Exact);
  }
  SECTION("clearance rows for some obstacles only") {
    checkDerivatives(testMap(true), ReactionConstraintKind::Exact, true);
  }
  // The task rows (collocation_task_rows.hpp), one kind of heading rule each.
  SECTION("max_speed, point_at heading, keep-in") {
    checkDerivatives(taskMap(HeadingRuleKind::kPointAt), ReactionConstraintKind::Exact);
  }
  SECTION("tangent heading") {
    checkDerivatives(taskMap(HeadingRuleKind::kTangent), ReactionConstraintKind::Exact);
  }
  SECTION("fixed heading, ball condition") {
    checkDerivatives(taskMap(HeadingRuleKind::kFixed), ReactionConstraintKind::Ball);
  }
  // The robust rows (docs/robust.md §5): their exact Hessian through v̇(v, U).
  SECTION("robust rows, every tolerance") {
    Map map = testMap(true);
    map.uncertainty = test::everyToleranceBox();
    checkDerivatives(map, ReactionConstraintKind::Exact);
  }
  // Segment durations T_s, waypoint disks, a heading rule per segment.
  SECTION("waypoints at knots, three segments") {
    checkDerivatives(waypointMap(), ReactionConstraintKind::Exact);
  }
  // The acceleration caps through v̇(v, U): v–U and U–U terms, a midpoint's voltages the knots'
  // mean (caps far below the guess's accelerations, so the multipliers matter).
  SECTION("max_acceleration and max_yaw_acceleration rows") {
    Map map = taskMap(HeadingRuleKind::kFixed);
    map.limits.motion.max_acceleration = 0.8;
    map.limits.motion.max_yaw_acceleration = 1.5;
    checkDerivatives(map, ReactionConstraintKind::Exact);
  }
  SECTION("acceleration caps with waypoints, ball condition") {
    Map map = waypointMap();
    map.limits.motion.max_acceleration = 0.8;
    map.limits.motion.max_yaw_acceleration = 1.5;
    checkDerivatives(map, ReactionConstraintKind::Ball);
  }
}

TEST_CASE("collocation: acceleration-cap rows at every point are the caps' margins",
          "[planner][collocation]") {
  const int K = 3;
  Map map = taskMap(HeadingRuleKind::kFree);
  map.keep_in.clear();
  map.limits.motion.max_yaw_rate.reset();
  const CollocationSetup setup = setupFor(map, K, ReactionConstraintKind::Exact);
  Map capped = map;
  capped.limits.motion.max_acceleration = 0.8;
  capped.limits.motion.max_yaw_acceleration = 1.5;
  const CollocationTranscription plain(map, setup), problem(capped, setup);
  // Two rows more per point (knots and midpoints), after its speed row.
  REQUIRE(problem.constraints() - plain.constraints() == 2 * (2 * K + 1));
  const CollocationGuess guess = straightGuess(map, K, 3.0);
  const std::vector<double> x = perturbed(problem, guess, 11);
  std::vector<double> g(problem.constraints()), g_plain(plain.constraints());
  problem.constraintValues(x.data(), g.data());
  plain.constraintValues(x.data(), g_plain.data());
  // The values another way: the physical acceleration of S and θ'' from v̇ at each point (a
  // midpoint's voltage the mean of its knots'), through (max² − q²)/(2 max). The rows of a point
  // are the last of its path rows: find them as the values the plain problem lacks.
  std::vector<double> expected;
  const int stride = 15;
  for (int p = 0; p < 2 * K + 1; ++p) {
    const int base = stride * (p / 2) + (p % 2 ? 9 : 0);
    const Vec3 v(x[base + 3], x[base + 4], x[base + 5]);
    Vec3 U;
    for (int i = 0; i < 3; ++i)
      U(i) = p % 2 ? 0.5 * (x[stride * (p / 2) + 6 + i] + x[stride * (p / 2 + 1) + 6 + i])
                   : x[base + 6 + i];
    const double a = accelerationOfS(*map.vehicle, v, U);
    const double w = yawAcceleration(*map.vehicle, v, U);
    expected.push_back((0.8 * 0.8 - a * a) / (2 * 0.8));
    expected.push_back((1.5 * 1.5 - w * w) / (2 * 1.5));
  }
  // Every expected value appears among the capped problem's rows, in order.
  std::size_t found = 0;
  for (std::size_t r = 0; r < g.size() && found < expected.size(); ++r)
    if (std::abs(g[r] - expected[found]) < 1e-9 * (1 + std::abs(expected[found]))) ++found;
  CHECK(found == expected.size());
}

TEST_CASE("collocation: waypoint knots with their segment durations and bounds",
          "[planner][collocation]") {
  const Map map = waypointMap();
  CollocationSetup setup = setupFor(map, 5, ReactionConstraintKind::Exact);
  addSegments(map, setup);
  const CollocationTranscription problem(map, setup);
  // Without the segments (one T): two variables and two rows fewer, the heading rule of
  // segment 1 (tangent: 2 rows) at no point.
  CollocationSetup single = setupFor(map, 5, ReactionConstraintKind::Exact);
  single.interval_fractions = setup.interval_fractions;
  const CollocationTranscription one(map, single);
  CHECK(problem.variables() == one.variables() + 2);
  // Points 5, 6, 7 and 8 (midpoint 2, knot 3, midpoint 3, knot 4) in segment 1: 2 tangent rows
  // instead of 1 point_at row each; rows 2 waypoint disks.
  CHECK(problem.constraints() == one.constraints() + 4 * (2 - 1) + 2);

  CollocationGuess guess = straightGuess(map, 5, 4.0);
  const std::vector<double> x = problem.pack(guess);
  const int n = problem.variables();
  // T_0 where T always was, T_1, T_2 last: each the guess's time over its segment.
  const int T0 = 15 * 5 + 9;
  CHECK(x[T0] == Approx(4.0 * 0.35));
  CHECK(x[n - 2] == Approx(4.0 * 0.5));
  CHECK(x[n - 1] == Approx(4.0 * 0.15));
  // Σ T_s and the same control-rate term as one T over the same mesh.
  CHECK(problem.objective(x.data()) == Approx(one.objective(one.pack(guess).data())));
  CollocationSolution solution;
  problem.unpack(x.data(), solution);
  CHECK(solution.duration == Approx(4.0));
  REQUIRE(solution.interval_fractions.size() == 5);
  for (int k = 0; k < 5; ++k)
    CHECK(solution.interval_fractions[k] == Approx(setup.interval_fractions[k]));
  // Doubling T_1 moves the mesh: segment 1's intervals get longer in the same ratio.
  std::vector<double> moved = x;
  moved[n - 2] *= 2;
  problem.unpack(moved.data(), solution);
  CHECK(solution.duration == Approx(6.0));
  CHECK(solution.interval_fractions[0] == Approx(0.1 / 0.35 * 1.4 / 6.0));
  CHECK(solution.interval_fractions[2] == Approx(0.2 / 0.5 * 4.0 / 6.0));
  CHECK(solution.segment_durations == std::vector<double>{x[T0], 4.0, x[n - 1]});
  // Bounds: the first waypoint knot (knot 2) faces 0.5 ± its tolerance and is at rest.
  std::vector<double> xl(n), xu(n), gl(problem.constraints()), gu(problem.constraints());
  problem.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  const int knot2 = 2 * 15;
  CHECK(xl[knot2 + 2] == Approx(0.5 - 0.1));
  CHECK(xu[knot2 + 2] == Approx(0.5 + 0.1));
  for (int j = 3; j < 6; ++j) CHECK((xl[knot2 + j] == 0.0 && xu[knot2 + j] == 0.0));
  CHECK(xl[4 * 15 + 2] < -1e18);                // the second has no heading
  CHECK(xl[4 * 15 + 3] < -1e18);                // nor stop
  CHECK(gu[problem.constraints() - 1] == 0.0);  // waypoint disks ≤ 0
  CHECK(gl[problem.constraints() - 1] < -1e18);
  // The disk row: zero on the circle of its tolerance round the waypoint.
  std::vector<double> on_disk = x;
  on_disk[knot2 + 0] = 1.0 + 0.05;
  on_disk[knot2 + 1] = 0.3;
  std::vector<double> g(problem.constraints());
  problem.constraintValues(on_disk.data(), g.data());
  CHECK(g[problem.constraints() - 2] == Approx(0.0).margin(1e-12));
  on_disk[knot2 + 0] = 1.0;
  problem.constraintValues(on_disk.data(), g.data());
  CHECK(g[problem.constraints() - 2] == Approx(-0.025));  // −tol/2 at the centre
}

TEST_CASE("collocation: one segment given explicitly is the problem without segments",
          "[planner][collocation]") {
  const Map map = taskMap(HeadingRuleKind::kTangent);
  CollocationSetup plain = setupFor(map, 4, ReactionConstraintKind::Exact);
  CollocationSetup explicit_segments = plain;
  explicit_segments.interval_segments.assign(4, 0);
  const CollocationTranscription a(map, plain), b(map, explicit_segments);
  REQUIRE(a.variables() == b.variables());
  REQUIRE(a.constraints() == b.constraints());
  REQUIRE(a.hessianNonzeros() == b.hessianNonzeros());
  const std::vector<double> x = perturbed(a, straightGuess(map, 4, 3.0), 5);
  std::vector<double> ga(a.constraints()), gb(b.constraints());
  a.constraintValues(x.data(), ga.data());
  b.constraintValues(x.data(), gb.data());
  CHECK(ga == gb);  // bit for bit
  CHECK(a.objective(x.data()) == b.objective(x.data()));
}

TEST_CASE("collocation: task rows only on task maps, max_yaw_rate bounds v3",
          "[planner][collocation]") {
  const int K = 3;
  const Map plain = testMap(true);
  const Map tasks = taskMap(HeadingRuleKind::kPointAt);
  const CollocationSetup setup = setupFor(plain, K, ReactionConstraintKind::Exact);
  const CollocationTranscription a(plain, setup), b(tasks, setup);
  REQUIRE(a.variables() == b.variables());
  // Per point: a speed row and a heading row, and from p = 1 the keep-in square's 4 edges.
  REQUIRE(b.constraints() - a.constraints() == 2 * (2 * K + 1) + 4 * (2 * K));
  REQUIRE(b.hessianNonzeros() - a.hessianNonzeros() == 3 * (2 * K + 1));  // x–y–θ off-diagonal
  std::vector<double> xl(b.variables()), xu(b.variables()), gl(b.constraints()),
      gu(b.constraints());
  b.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  const double bound = tasks.vehicle->lambda() * *tasks.limits.motion.max_yaw_rate;
  REQUIRE(xu[15 + 5] == bound);  // knot 1's v3 (knot 0 is the fixed start)
  REQUIRE(xl[15 + 5] == -bound);
  // The task rows are inequalities ≥ 0, as every path row.
  std::vector<double> al(a.variables()), au(a.variables()), agl(a.constraints()),
      agu(a.constraints());
  a.bounds(al.data(), au.data(), agl.data(), agu.data());
  auto inequalities = [](const std::vector<double>& lo, const std::vector<double>& hi) {
    int count = 0;
    for (std::size_t r = 0; r < lo.size(); ++r) count += lo[r] == 0.0 && hi[r] > 1e18;
    return count;
  };
  REQUIRE(inequalities(gl, gu) - inequalities(agl, agu) == b.constraints() - a.constraints());
  REQUIRE(al[15 + 5] < -1e18);  // no yaw-rate bound on the single move
}

TEST_CASE("collocation: clearance rows for some obstacles are those rows of the full problem",
          "[planner][collocation]") {
  const Map map = testMap(true);
  const int K = 4, P = 2 * K + 1;
  const CollocationSetup full_setup = setupFor(map, K, ReactionConstraintKind::Exact);
  CollocationSetup some_setup = full_setup;
  some_setup.clearance_obstacles = alternatingObstacles(map, P);
  const CollocationTranscription full(map, full_setup), some(map, some_setup);
  REQUIRE(full.variables() == some.variables());
  // Rows left out: per point p >= 1, the obstacles with p + o odd (a circle is one row, a hull
  // one row per vertex).
  std::vector<int> rows_of;
  for (std::size_t c = 0; c < map.circles.size(); ++c) rows_of.push_back(1);
  for (std::size_t b = 0; b < map.boxes.size(); ++b) rows_of.push_back(4);
  for (const PolygonObstacle& polygon : map.polygons)
    rows_of.push_back(static_cast<int>(polygon.vertices.size()));
  int left_out = 0;
  for (int p = 1; p < P; ++p)
    for (std::size_t o = 0; o < rows_of.size(); ++o)
      if ((p + static_cast<int>(o)) % 2 == 1) left_out += rows_of[o];
  REQUIRE(left_out > 0);
  CHECK(some.constraints() == full.constraints() - left_out);

  const std::vector<double> x = perturbed(full, straightGuess(map, K, 3.0), 11);
  std::vector<double> g_full(full.constraints()), g_some(some.constraints());
  full.constraintValues(x.data(), g_full.data());
  some.constraintValues(x.data(), g_some.data());
  // Every row of the smaller problem is a row of the full one, in the same order.
  std::size_t j = 0;
  for (double value : g_some) {
    while (j < g_full.size() && std::abs(g_full[j] - value) > 1e-12) ++j;
    REQUIRE(j < g_full.size());
    ++j;
  }
}

TEST_CASE("collocation: Ipopt's second-order derivative checker finds no error",
          "[planner][collocation]") {
  const Map map = testMap(true);
  for (ReactionConstraintKind kind :
       {ReactionConstraintKind::Exact, ReactionConstraintKind::Ball}) {
    const int K = 5;
    const CollocationSetup setup = setupFor(map, K, kind);
    CollocationGuess guess = straightGuess(map, K, 3.0);
    for (std::size_t p = 1; p < guess.points.size(); ++p)  // generic, off the straight line
      guess.points[p] += 0.05 * CollocationPoint::LinSpaced(-1.0, 1.0) * std::sin(double(p));
    IpoptSettings ipopt;
    ipopt.derivative_test = "second-order";
    ipopt.derivative_test_tolerance = 1e-4;
    ipopt.max_iterations = 0;
    ipopt.output_file = (std::filesystem::temp_directory_path() /
                         ("omniplan_derivative_check_" + std::to_string(::getpid()) +
                          (kind == ReactionConstraintKind::Exact ? "_exact" : "_ball") + ".log"))
                            .string();
    std::remove(ipopt.output_file.c_str());
    solveCollocation(map, setup, guess, ipopt);
    const std::string log = readFile(ipopt.output_file);
    INFO(log.substr(0, 4000));
    REQUIRE(log.find("Starting derivative checker for second derivatives") != std::string::npos);
    CHECK(log.find("Derivative checker detected") == std::string::npos);
    CHECK(log.find("No errors detected by derivative checker.") != std::string::npos);
    std::remove(ipopt.output_file.c_str());
  }
}
