// The mesh policy of the refinement, and which obstacles get clearance rows where.
#include "mesh_policy.hpp"

#include <algorithm>

#include "mesh.hpp"
#include "omniplan/constraints/clearance.hpp"

namespace omniplan {

namespace {

int obstacleCount(const Map& map) {
  return static_cast<int>(map.circles.size() + map.boxes.size() + map.polygons.size());
}

// Position of S on the written trajectory at `time` (linear between its points).
Eigen::Vector2d positionAt(const Trajectory& trajectory, double time) {
  const std::size_t j = segmentOf(trajectory.t, time);
  const double a =
      std::clamp((time - trajectory.t[j]) / (trajectory.t[j + 1] - trajectory.t[j]), 0.0, 1.0);
  return (1 - a) * trajectory.states[j].head<2>() + a * trajectory.states[j + 1].head<2>();
}

// Between nodes the replay may dip below what the nodes hold: the node margin grows by the
// excess, at most `step` per round and `cap` in all.
double tightened(double margin, double excess, double step, double cap) {
  return excess > 0 ? std::min(cap, margin + std::min(excess, step)) : margin;
}

// Wheel rows (N_i − ε, μN_i ± F_i) take the whole excess at once, up to 0.1 N: a smaller step
// (5 mN before) left the friction-limited cluttered map up to four rounds behind its replay.
// 0.1 N is 1 % of the shipped 3 kg vehicle's static wheel load m g / 3.
constexpr double kForceStep = 0.1, kForceCap = 0.1;  // N

}  // namespace

MeshDecision decideNextMesh(const Map& map, const MeshRoundOutcome& round) {
  const CollocationSetup& setup = round.setup;
  const int K = static_cast<int>(setup.interval_fractions.size());
  const bool selected = !setup.clearance_obstacles.empty();  // some obstacles left out somewhere
  const std::vector<double> s = pointTimes(setup.interval_fractions);
  const double t0 = round.candidate.t.front();
  auto intervalAt = [&](double time) {
    const int p = static_cast<int>(segmentOf(s, (time - t0) / round.duration));
    return std::min(p / 2, K - 1);
  };
  MeshDecision decision;
  // Refine where the replay found trouble, and where the replay drifts from the nodes.
  double reaction_excess = 0, clearance_excess = 0, friction_excess = 0;
  for (const Violation& violation : round.verification.violations) {
    const int first = intervalAt(std::min(violation.t_start, violation.t));
    const int last = intervalAt(std::max(violation.t_end, violation.t));
    for (int k = first; k <= last; ++k) decision.bisect.insert(k);
    switch (violation.what) {
      case ViolationKind::kReaction:
        reaction_excess = std::max(reaction_excess, violation.amount);
        break;
      case ViolationKind::kFriction:
        friction_excess = std::max(friction_excess, violation.amount);
        break;
      case ViolationKind::kBounds:
        clearance_excess = std::max(clearance_excess, violation.amount);
        break;
      case ViolationKind::kClearance: {
        clearance_excess = std::max(clearance_excess, violation.amount);
        constexpr double kBand = 0.05;  // m: the replay may drift this far from the knots
        if (selected && !clearanceRowsCover(map, setup.clearance_obstacles,
                                            positionAt(round.candidate, violation.t), 2 * first,
                                            2 * last + 2, kBand))
          decision.restart_with_every_obstacle = true;
        break;
      }
      default:  // voltage, goal, deviation, ...: only the mesh
        break;
    }
  }
  decision.reaction_margin_extra =
      tightened(setup.reaction_margin_extra, reaction_excess, kForceStep, kForceCap);
  decision.friction_margin_extra =
      tightened(setup.friction_margin_extra, friction_excess, kForceStep, kForceCap);
  decision.clearance_margin = tightened(setup.clearance_margin, clearance_excess, 0.002, 0.01);
  const std::vector<double>& errors = round.replay_errors;
  double worst = 0;
  for (double error : errors) worst = std::max(worst, error);
  for (int k = 0; k < static_cast<int>(errors.size()); ++k)
    if (errors[k] >= 0.25 * worst && errors[k] > 1e-6) decision.bisect.insert(k);
  if (decision.bisect.empty())
    for (int k = 0; k < K; ++k) decision.bisect.insert(k);
  return decision;
}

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
  // The occupancy grid's row is at every point (collocation_task_rows.hpp): near its blocked
  // cells, the point is covered.
  const bool grid_near = map.grid && map.grid->field->value(position).value - footprint < band;
  return any || grid_near;  // none near: cannot tell which, so not covered
}

}  // namespace omniplan
