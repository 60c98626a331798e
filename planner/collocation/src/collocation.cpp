// refineTrajectory: resample the initial trajectory, solve the Hermite–Simpson NLP, verify the
// written knots by dense replay, bisect the mesh where the replay disagrees, repeat.
#include "omniplan/collocation/collocation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include "collocation_problem.hpp"
#include "omniplan/constraints/clearance.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"
#include "route_shortcut.hpp"

namespace omniplan {

namespace {

constexpr double kPi = 3.14159265358979323846;
using State6 = Eigen::Matrix<double, 6, 1>;

// θ made continuous along the trajectory (no 2π jumps between samples).
std::vector<PlanarState> unwrapCourse(const std::vector<PlanarState>& states) {
  std::vector<PlanarState> out = states;
  for (std::size_t i = 1; i < out.size(); ++i) {
    const double jump = out[i](2) - out[i - 1](2);
    out[i](2) -= 2 * kPi * std::round(jump / (2 * kPi));
  }
  return out;
}

// Index k with t[k] ≤ time < t[k+1] (clamped to the table).
std::size_t segmentOf(const std::vector<double>& t, double time) {
  if (time <= t.front()) return 0;
  if (time >= t.back()) return t.size() - 2;
  const auto it = std::upper_bound(t.begin(), t.end(), time);
  return static_cast<std::size_t>(it - t.begin()) - 1;
}

// Normalised time s ∈ [0, 1] of every point (knots and midpoints) of a mesh.
std::vector<double> pointTimes(const std::vector<double>& fractions) {
  std::vector<double> s;
  s.reserve(2 * fractions.size() + 1);
  double knot = 0;
  s.push_back(0.0);
  for (double tau : fractions) {
    s.push_back(knot + 0.5 * tau);
    knot += tau;
    s.push_back(knot);
  }
  s.back() = 1.0;
  return s;
}

// The initial trajectory sampled at the collocation points of a uniform mesh.
CollocationGuess resample(const Map& map, const Trajectory& initial, int intervals) {
  const std::vector<PlanarState> states = unwrapCourse(initial.states);
  const std::vector<double>& t = initial.t;
  const double t0 = t.front(), duration = initial.duration();
  const std::vector<double> s = pointTimes(std::vector<double>(intervals, 1.0 / intervals));
  const bool hold = initial.control_interpolation == ControlInterpolation::ZeroOrderHold;
  const double U_max = map.limits.voltage;
  CollocationGuess guess;
  guess.duration = duration;
  guess.points.resize(s.size());
  for (std::size_t p = 0; p < s.size(); ++p) {
    const double time = t0 + s[p] * duration;
    const std::size_t k = segmentOf(t, time);
    const double a = std::clamp((time - t[k]) / (t[k + 1] - t[k]), 0.0, 1.0);
    CollocationPoint& z = guess.points[p];
    z.head<6>() = (1 - a) * states[k] + a * states[k + 1];
    Vec3 U;
    if (hold)
      U = initial.controls[std::min(k, initial.controls.size() - 1)];
    else
      U = (1 - a) * initial.controls[k] +
          a * initial.controls[std::min(k + 1, initial.controls.size() - 1)];
    z.tail<3>() = U.cwiseMax(-U_max).cwiseMin(U_max);
  }
  guess.points.front().head<6>() << map.start.x, map.start.y, map.start.theta, map.start.v;
  return guess;
}

// The initial trajectory's path retimed: positions along its arc length with a rest-to-rest
// smoothstep r(s) = 3s² − 2s³ over `duration`, the course turned by the same r from the start's to
// `goal_course`, pseudovelocities from those, voltages by inverse dynamics (clamped to U_max).
// OMPL's own timing and headings are exploratory (pauses, spins); this keeps only its route.
CollocationGuess retime(const Map& map, const Trajectory& initial, int intervals, double duration,
                        double goal_course) {
  const Vehicle& vehicle = *map.vehicle;
  std::vector<double> arc{0.0};
  for (std::size_t j = 1; j < initial.states.size(); ++j)
    arc.push_back(arc.back() +
                  (initial.states[j].head<2>() - initial.states[j - 1].head<2>()).norm());
  const double length = arc.back();
  const std::vector<double> s = pointTimes(std::vector<double>(intervals, 1.0 / intervals));
  const double theta0 = map.start.theta;
  CollocationGuess guess;
  guess.duration = duration;
  guess.points.resize(s.size());
  for (std::size_t p = 0; p < s.size(); ++p) {
    const double r = 3 * s[p] * s[p] - 2 * s[p] * s[p] * s[p];
    const double r_dot = (6 * s[p] - 6 * s[p] * s[p]) / duration;
    Eigen::Vector2d position = initial.states.front().head<2>(),
                    direction = Eigen::Vector2d::Zero();
    if (length > 1e-9) {
      const double sigma = r * length;
      const std::size_t j = segmentOf(arc, sigma);
      const double a = arc[j + 1] > arc[j]
                           ? std::clamp((sigma - arc[j]) / (arc[j + 1] - arc[j]), 0.0, 1.0)
                           : 0.0;
      const Eigen::Vector2d pa = initial.states[j].head<2>(), pb = initial.states[j + 1].head<2>();
      position = (1 - a) * pa + a * pb;
      if ((pb - pa).norm() > 0) direction = (pb - pa).normalized();
    }
    const double theta = theta0 + r * (goal_course - theta0);
    const Eigen::Vector2d world_velocity = direction * length * r_dot;
    const double c = std::cos(theta), sn = std::sin(theta);
    CollocationPoint& z = guess.points[p];
    z << position, theta, world_velocity(0) * c + world_velocity(1) * sn,
        -world_velocity(0) * sn + world_velocity(1) * c,
        vehicle.lambda() * r_dot * (goal_course - theta0), 0.0, 0.0, 0.0;
  }
  // Voltages from v̇ by finite differences over the points.
  const double U_max = map.limits.voltage;
  for (std::size_t p = 0; p < s.size(); ++p) {
    const std::size_t a = p == 0 ? 0 : p - 1, b = std::min(p + 1, s.size() - 1);
    const Vec3 v = guess.points[p].segment<3>(3);
    const Vec3 v_dot = (guess.points[b].segment<3>(3) - guess.points[a].segment<3>(3)) /
                       ((s[b] - s[a]) * duration);
    guess.points[p].tail<3>() = inverseDynamics(vehicle, v, v_dot).cwiseMax(-U_max).cwiseMin(U_max);
  }
  guess.points.front().head<6>() << map.start.x, map.start.y, map.start.theta, map.start.v;
  return guess;
}

// Replays one interval's piecewise-linear voltages (knot, midpoint, knot) with classical RK4
// from the knot state; returns the largest deviation from the collocation states at the
// midpoint and the next knot, per unit of a state-scaled norm (m, rad, m/s alike).
double intervalReplayError(const Vehicle& vehicle, const CollocationPoint& z0,
                           const CollocationPoint& zm, const CollocationPoint& z1, double h) {
  constexpr int kSubsteps = 16;  // per half interval
  State6 s = z0.head<6>();
  double worst = 0;
  const CollocationPoint* ends[3] = {&z0, &zm, &z1};
  for (int half = 0; half < 2; ++half) {
    const Vec3 Ua = ends[half]->tail<3>(), Ub = ends[half + 1]->tail<3>();
    const double dt = 0.5 * h / kSubsteps;
    auto rhs = [&](const State6& state, double a) {
      CollocationPoint z;
      z << state, (1 - a) * Ua + a * Ub;
      return State6(collocationDynamics(vehicle, z));
    };
    for (int i = 0; i < kSubsteps; ++i) {
      const double a0 = double(i) / kSubsteps, a1 = double(i + 1) / kSubsteps;
      const double am = 0.5 * (a0 + a1);
      const State6 k1 = rhs(s, a0);
      const State6 k2 = rhs(s + 0.5 * dt * k1, am);
      const State6 k3 = rhs(s + 0.5 * dt * k2, am);
      const State6 k4 = rhs(s + dt * k3, a1);
      s += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    worst = std::max(worst, (s - ends[half + 1]->head<6>()).cwiseAbs().maxCoeff());
  }
  return worst;
}

// HS state interpolant (cubic Hermite through the knots with slopes F) at fraction a of an
// interval of length h.
State6 hermiteState(const Vehicle& vehicle, const CollocationPoint& z0, const CollocationPoint& z1,
                    double h, double a) {
  const State6 f0 = collocationDynamics(vehicle, z0), f1 = collocationDynamics(vehicle, z1);
  const double a2 = a * a, a3 = a2 * a;
  return (2 * a3 - 3 * a2 + 1) * z0.head<6>() + (a3 - 2 * a2 + a) * h * f0 +
         (-2 * a3 + 3 * a2) * z1.head<6>() + (a3 - a2) * h * f1;
}

// Splits the marked intervals in two; the old midpoint becomes a knot, the new midpoints come
// from the HS interpolant (states) and linear interpolation (voltages).
void bisect(const Vehicle& vehicle, const std::set<int>& marked, std::vector<double>& fractions,
            CollocationGuess& guess, double duration) {
  std::vector<double> new_fractions;
  std::vector<CollocationPoint> points;
  points.push_back(guess.points[0]);
  for (int k = 0; k < static_cast<int>(fractions.size()); ++k) {
    const CollocationPoint& z0 = guess.points[2 * k];
    const CollocationPoint& zm = guess.points[2 * k + 1];
    const CollocationPoint& z1 = guess.points[2 * k + 2];
    if (!marked.count(k)) {
      new_fractions.push_back(fractions[k]);
      points.push_back(zm);
      points.push_back(z1);
      continue;
    }
    const double h = fractions[k] * duration;
    CollocationPoint q1, q3;
    q1 << hermiteState(vehicle, z0, z1, h, 0.25), 0.5 * (z0.tail<3>() + zm.tail<3>());
    q3 << hermiteState(vehicle, z0, z1, h, 0.75), 0.5 * (zm.tail<3>() + z1.tail<3>());
    new_fractions.push_back(0.5 * fractions[k]);
    new_fractions.push_back(0.5 * fractions[k]);
    points.push_back(q1);
    points.push_back(zm);
    points.push_back(q3);
    points.push_back(z1);
  }
  fractions = std::move(new_fractions);
  guess.points = std::move(points);
  guess.separation_angles.clear();
}

// The refined trajectory as written: every knot and midpoint, voltages linear between them.
Trajectory candidateTrajectory(const Map& map, const Trajectory& initial,
                               const std::vector<double>& fractions,
                               const CollocationSolution& solution) {
  const Vehicle& vehicle = *map.vehicle;
  const double U_max = map.limits.voltage;
  Trajectory out;
  out.map = initial.map.empty() ? map.name : initial.map;
  out.vehicle = vehicle.params();
  out.stage = "refined";
  out.control_interpolation = ControlInterpolation::Linear;
  out.reaction_margin = map.limits.reaction_margin;
  out.voltage_limit = U_max;
  out.planner = initial.planner.empty() ? "hermite-simpson" : initial.planner + "+hermite-simpson";
  out.seed = initial.seed;
  const std::vector<double> s = pointTimes(fractions);
  const double t0 = initial.t.empty() ? 0.0 : initial.t.front();
  for (std::size_t p = 0; p < s.size(); ++p) {
    const CollocationPoint& z = solution.points[p];
    // Ipopt may relax bounds by ~1e-8 relative: the written voltages respect U_max exactly.
    const Vec3 U = Vec3(z.tail<3>()).cwiseMax(-U_max).cwiseMin(U_max);
    out.t.push_back(t0 + s[p] * solution.duration);
    out.states.push_back(z.head<6>());
    out.controls.push_back(U);
    out.reactions.push_back(reactions(vehicle, Vec3(z.segment<3>(3)), U));
  }
  return out;
}

double activeFraction(const Trajectory& trajectory, double margin) {
  if (trajectory.reactions.empty()) return 0;
  std::size_t active = 0;
  for (const Vec3& N : trajectory.reactions)
    if (N.minCoeff() - margin < 0.05) ++active;
  return double(active) / double(trajectory.reactions.size());
}

int obstacleCount(const Map& map) {
  return static_cast<int>(map.circles.size() + map.boxes.size() + map.polygons.size());
}

// The obstacles that get clearance rows at each point (numbered as in CollocationSetup): those
// that come within `window` of the footprint along the guess near that point, a fifth of the
// points either side, since the optimum retimes the route.
std::vector<std::vector<int>> nearbyObstacles(const Map& map, const CollocationGuess& guess,
                                              double window) {
  const int P = static_cast<int>(guess.points.size());
  const double reach = window + map.vehicle->params().footprint_radius;
  const int O = obstacleCount(map);
  std::vector<std::vector<char>> near(P, std::vector<char>(O));
  for (int p = 0; p < P; ++p)
    for (int o = 0; o < O; ++o)
      near[p][o] = obstacleDistance(map, o, guess.points[p].head<2>()) < reach;
  const int spread = P / 5 + 1;
  std::vector<std::vector<int>> selected(P);
  for (int p = 0; p < P; ++p)
    for (int o = 0; o < O; ++o)
      for (int j = std::max(0, p - spread); j <= std::min(P - 1, p + spread); ++j)
        if (near[j][o]) {
          selected[p].push_back(o);
          break;
        }
  return selected;
}

const char* conditionName(ReactionConstraintKind kind) {
  return kind == ReactionConstraintKind::Exact ? "exact" : "ball";
}

}  // namespace

double obstacleDistance(const Map& map, int o, const Eigen::Vector2d& position) {
  const int circles = static_cast<int>(map.circles.size());
  const int boxes = static_cast<int>(map.boxes.size());
  if (o < circles) return signedDistance(map.circles[o], position).value;
  if (o < circles + boxes) return signedDistance(map.boxes[o - circles], position).value;
  return signedDistance(map.polygons[o - circles - boxes], position).value;
}

bool clearanceRowsCover(const Map& map, const std::vector<std::vector<int>>& selection,
                        const Eigen::Vector2d& position, int first_point, int last_point,
                        double band) {
  const double footprint = map.vehicle->params().footprint_radius;
  bool any = false;
  for (int o = 0; o < obstacleCount(map); ++o) {
    if (obstacleDistance(map, o, position) - footprint >= band) continue;
    any = true;
    for (int p = first_point; p <= last_point; ++p) {
      const std::vector<int>& rows = selection[p];
      if (std::find(rows.begin(), rows.end(), o) == rows.end()) return false;
    }
  }
  return any;  // none near: cannot tell which, so not covered
}

RefinementResult refineTrajectory(const Map& map, const Trajectory& initial,
                                  const RefinementOptions& options) {
  if (!map.vehicle) throw InputError("map.vehicle", "missing");
  if (options.intervals < 1) throw InputError("refinement.intervals", "must be at least 1");
  if (options.max_mesh_rounds < 0)
    throw InputError("refinement.max_mesh_rounds", "must be at least 0");
  if (initial.t.size() < 2 || initial.states.size() != initial.t.size() || initial.controls.empty())
    throw InputError("trajectory", "needs at least two knots with states and controls");
  if (!(initial.duration() > 0)) throw InputError("trajectory.t", "duration must be > 0");
  const auto wall_start = std::chrono::steady_clock::now();
  const Vehicle& vehicle = *map.vehicle;

  std::vector<double> fractions(options.intervals, 1.0 / options.intervals);
  auto nearestCourse = [&](double course) {  // the goal course's representative nearest `course`
    return map.goal.theta + 2 * kPi * std::round((course - map.goal.theta) / (2 * kPi));
  };
  CollocationGuess guess;
  double goal_course = 0;
  if (options.initial_guess == InitialGuessKind::Resampled) {
    guess = resample(map, initial, options.intervals);
    goal_course = nearestCourse(guess.points.back()(2));
  } else {
    goal_course = nearestCourse(map.start.theta);
    const Trajectory route =
        options.initial_guess == InitialGuessKind::Shortcut ? shortcutRoute(map, initial) : initial;
    double length = 0;
    for (std::size_t j = 1; j < route.states.size(); ++j)
      length += (route.states[j].head<2>() - route.states[j - 1].head<2>()).norm();
    // A deliberately slow start: the bang-bang time of the route at 1 m/s², at least 1 s.
    const double duration = std::max(1.0, 2 * std::sqrt(length / 1.0));
    guess = retime(map, route, options.intervals, duration, goal_course);
  }

  CollocationSetup setup;
  setup.interval_fractions = fractions;
  setup.condition = options.condition;
  setup.reaction_margin_extra = options.reaction_margin_extra;
  setup.clearance_margin = options.clearance_margin;
  setup.friction_margin_extra = options.reaction_margin_extra;
  // The replay drifts slightly from the nodes: aim at the inner half of the goal region.
  setup.goal_position_tolerance = 0.5 * map.goal.position_tolerance;
  setup.goal_theta_tolerance = 0.5 * map.goal.theta_tolerance;
  setup.goal_theta = goal_course;
  setup.control_rate_weight = options.control_rate_weight;
  setup.tangent_circle_radius = options.tangent_circle_radius;
  setup.min_duration = 1e-3 * std::min(initial.duration(), guess.duration);
  setup.max_duration = options.max_duration > 0 ? options.max_duration
                                                : 10 * std::max(initial.duration(), guess.duration);

  IpoptSettings ipopt;
  ipopt.exact_hessian = options.exact_hessian;
  ipopt.finite_difference_jacobian = options.finite_difference_jacobian;
  ipopt.max_iterations = options.max_iterations;
  ipopt.max_cpu_time = options.max_cpu_time;
  ipopt.verbose = options.verbose;
  ipopt.options = options.ipopt_options;
  ipopt.user_scaling = options.user_scaling;

  RefinementResult result;
  bool every_obstacle = !(options.clearance_window > 0);
  const CollocationGuess first_guess = guess;
  const std::vector<double> first_fractions = fractions;
  bool cold_start = true;  // from the first guess (else from the previous round's answer)
  for (int round = 0;; ++round) {
    setup.interval_fractions = fractions;
    setup.clearance_obstacles.clear();
    const bool selected = !every_obstacle;
    if (selected) setup.clearance_obstacles = nearbyObstacles(map, guess, options.clearance_window);
    guess.duration = std::min(std::max(guess.duration, setup.min_duration), setup.max_duration);
    IpoptSettings round_ipopt = ipopt;
    if (options.time_limit > 0) {
      const double left =
          options.time_limit -
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
      if (left <= 0) {
        result.ipopt_status = "Maximum_CpuTime_Exceeded";
        char text[96];
        std::snprintf(text, sizeof text,
                      "the refinement time limit (%g s) ran out before mesh round %d",
                      options.time_limit, round);
        result.message = text;
        break;
      }
      round_ipopt.max_cpu_time = std::min(round_ipopt.max_cpu_time, left);
    }
    // A re-solve starts next to its answer: keep the barrier small so Ipopt does not push the
    // iterate back into the interior and rediscover the active set.
    if (!cold_start) round_ipopt.options = options.warm_start_ipopt_options + "\n" + ipopt.options;
    cold_start = false;
    double last_report = -std::numeric_limits<double>::infinity();
    if (options.progress)
      round_ipopt.on_iteration = [&, round](int iteration, double objective, double infeasibility) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
        if (elapsed - last_report < options.progress_interval) return;
        last_report = elapsed;
        RefinementProgress progress;
        progress.elapsed = elapsed;
        progress.round = round;
        progress.intervals = static_cast<int>(fractions.size());
        progress.iterations = iteration;
        progress.objective = objective;
        progress.infeasibility = infeasibility;
        options.progress(progress);
      };
    const CollocationSolution solution = solveCollocation(map, setup, guess, round_ipopt);
    result.ipopt_status = solution.status;
    result.iterations += solution.iterations;
    result.mesh_rounds = round;
    RefinementRound summary;
    summary.intervals = static_cast<int>(fractions.size());
    summary.ipopt_status = solution.status;
    summary.iterations = solution.iterations;
    summary.ipopt_time = solution.solve_time;
    summary.linear_system_time = solution.linear_system_time;
    summary.variables = solution.variables;
    summary.constraints = solution.constraints;
    summary.duration = solution.duration;
    if (!solution.solved) {
      result.rounds.push_back(summary);
      break;
    }

    Trajectory candidate = candidateTrajectory(map, initial, fractions, solution);
    result.verification = verifyTrajectory(map, candidate, options.verification);
    result.active_fraction = activeFraction(candidate, map.limits.reaction_margin);
    summary.verified = result.verification.passed;
    if (!result.verification.violations.empty()) {
      summary.worst_violation = result.verification.violations.front().what;
      summary.worst_amount = result.verification.violations.front().amount;
    }
    result.rounds.push_back(summary);
    if (result.verification.passed) {
      result.success = true;
      result.trajectory = std::move(candidate);
      break;
    }
    if (round >= options.max_mesh_rounds) break;

    // Refine where the replay found trouble, and where the replay drifts from the nodes.
    std::set<int> marked;
    const int K = static_cast<int>(fractions.size());
    const std::vector<double> s = pointTimes(fractions);
    const double t0 = candidate.t.front();
    auto intervalAt = [&](double time) {
      const int p = static_cast<int>(segmentOf(s, (time - t0) / solution.duration));
      return std::min(p / 2, K - 1);
    };
    double reaction_excess = 0, clearance_excess = 0, friction_excess = 0;
    for (const Violation& violation : result.verification.violations) {
      const double begin = std::min(violation.t_start, violation.t);
      const double end = std::max(violation.t_end, violation.t);
      for (int k = intervalAt(begin); k <= intervalAt(end); ++k) marked.insert(k);
      if (violation.what == "reaction")
        reaction_excess = std::max(reaction_excess, violation.amount);
      if (violation.what == "clearance" || violation.what == "bounds")
        clearance_excess = std::max(clearance_excess, violation.amount);
      if (violation.what == "clearance" && selected) {
        // An obstacle left out of the rows there: the answer may run through it.
        const std::size_t j = segmentOf(candidate.t, violation.t);
        const double a = std::clamp(
            (violation.t - candidate.t[j]) / (candidate.t[j + 1] - candidate.t[j]), 0.0, 1.0);
        const Eigen::Vector2d position =
            (1 - a) * candidate.states[j].head<2>() + a * candidate.states[j + 1].head<2>();
        constexpr double kBand = 0.05;  // m: the replay may drift this far from the knots
        if (!clearanceRowsCover(map, setup.clearance_obstacles, position, 2 * intervalAt(begin),
                                2 * intervalAt(end) + 2, kBand))
          every_obstacle = true;
      }
      if (violation.what == "friction")
        friction_excess = std::max(friction_excess, violation.amount);
    }
    // Between nodes the replay may dip a little below what the nodes hold: tighten the node
    // margins by a bounded step (they stay small next to the 0.05 N "active" band).
    auto tighten = [](double& margin, double excess, double step, double cap) {
      if (excess > 0) margin = std::min(cap, margin + std::min(excess, step));
    };
    tighten(setup.reaction_margin_extra, reaction_excess, 0.005, 0.03);
    tighten(setup.friction_margin_extra, friction_excess, 0.005, 0.03);
    tighten(setup.clearance_margin, clearance_excess, 0.002, 0.01);
    std::vector<double> errors(K);
    double worst = 0;
    for (int k = 0; k < K; ++k) {
      errors[k] = intervalReplayError(vehicle, solution.points[2 * k], solution.points[2 * k + 1],
                                      solution.points[2 * k + 2], fractions[k] * solution.duration);
      worst = std::max(worst, errors[k]);
    }
    for (int k = 0; k < K; ++k)
      if (errors[k] >= 0.25 * worst && errors[k] > 1e-6) marked.insert(k);
    if (marked.empty())
      for (int k = 0; k < K; ++k) marked.insert(k);

    if (selected && every_obstacle) {
      // A clearance violation with obstacles left out: the answer may run through one of them,
      // a poor start. Solve again from the first guess with every obstacle.
      guess = first_guess;
      fractions = first_fractions;
      cold_start = true;
      continue;
    }
    guess.points = solution.points;
    guess.duration = solution.duration;
    bisect(vehicle, marked, fractions, guess, solution.duration);
  }
  result.solve_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (result.success) {
    Trajectory& out = result.trajectory;
    out.planning_time = initial.planning_time + result.solve_time;
    out.verification = result.verification.toJson();
    out.verification["refinement"] = {
        {"condition", conditionName(options.condition)},
        {"ipopt_status", result.ipopt_status},
        {"ipopt_iterations", result.iterations},
        {"mesh_rounds", result.mesh_rounds},
        {"intervals", static_cast<int>(fractions.size())},
        {"active_fraction", result.active_fraction},
        {"refine_time", result.solve_time},
        {"initial_duration", initial.duration()},
    };
  } else if (!result.message.empty()) {
    // the time limit: said above
  } else if (result.ipopt_status == "Solve_Succeeded" ||
             result.ipopt_status == "Solved_To_Acceptable_Level") {
    result.message = "the refined trajectory failed verification after " +
                     std::to_string(result.mesh_rounds) + " mesh refinement rounds";
  } else {
    result.message = "Ipopt failed: " + result.ipopt_status;
  }
  return result;
}

}  // namespace omniplan
