// Mesh operations of the refinement (docs/planning.md §4).
#include "mesh.hpp"

#include <algorithm>
#include <cmath>

namespace omniplan {

namespace {

using State6 = Eigen::Matrix<double, 6, 1>;

// Replay error of one interval of length h (see intervalReplayErrors).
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

}  // namespace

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

std::size_t segmentOf(const std::vector<double>& t, double time) {
  if (time <= t.front()) return 0;
  if (time >= t.back()) return t.size() - 2;
  const auto it = std::upper_bound(t.begin(), t.end(), time);
  return static_cast<std::size_t>(it - t.begin()) - 1;
}

std::vector<double> intervalReplayErrors(const Vehicle& vehicle,
                                         const std::vector<CollocationPoint>& points,
                                         const std::vector<double>& fractions, double duration) {
  std::vector<double> errors(fractions.size());
  for (std::size_t k = 0; k < fractions.size(); ++k)
    errors[k] = intervalReplayError(vehicle, points[2 * k], points[2 * k + 1], points[2 * k + 2],
                                    fractions[k] * duration);
  return errors;
}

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

CollocationGuess resampleSolution(const Vehicle& vehicle, const CollocationGuess& from,
                                  const std::vector<double>& from_fractions,
                                  const std::vector<double>& fractions) {
  const std::vector<double> t_from = pointTimes(from_fractions), t = pointTimes(fractions);
  CollocationGuess out;
  out.duration = from.duration;
  out.duals = from.duals;
  out.points.reserve(t.size());
  for (double s : t) {
    const std::size_t k = std::min(segmentOf(t_from, s) / 2, from_fractions.size() - 1);
    const double start = t_from[2 * k], tau = from_fractions[k];
    const double a = std::clamp((s - start) / tau, 0.0, 1.0);
    const CollocationPoint& z0 = from.points[2 * k];
    const CollocationPoint& zm = from.points[2 * k + 1];
    const CollocationPoint& z1 = from.points[2 * k + 2];
    const double hits[3] = {0.0, 0.5, 1.0};  // a point of the old mesh: itself, exactly
    const CollocationPoint* own[3] = {&z0, &zm, &z1};
    const CollocationPoint* hit = nullptr;
    for (int i = 0; i < 3; ++i)
      if (std::abs(a - hits[i]) * tau <= 1e-12) hit = own[i];
    if (hit) {
      out.points.push_back(*hit);
      continue;
    }
    CollocationPoint z;
    z.head<6>() = hermiteState(vehicle, z0, z1, tau * from.duration, a);
    // Voltages linear on each half interval, as the solve has them.
    z.tail<3>() = a < 0.5 ? Vec3((1 - 2 * a) * z0.tail<3>() + 2 * a * zm.tail<3>())
                          : Vec3((2 - 2 * a) * zm.tail<3>() + (2 * a - 1) * z1.tail<3>());
    out.points.push_back(z);
  }
  return out;
}

void bisectSegments(const std::set<int>& marked, std::vector<int>& interval_segments) {
  std::vector<int> split;
  for (int k = 0; k < static_cast<int>(interval_segments.size()); ++k) {
    split.push_back(interval_segments[k]);
    if (marked.count(k)) split.push_back(interval_segments[k]);
  }
  interval_segments = std::move(split);
}

}  // namespace omniplan
