// Homotopy signatures of routes (docs/planning.md §3.2).
#include "omniplan/planner/homotopy.hpp"

#include <algorithm>
#include <cmath>

#include "omniplan/dynamics/angles.hpp"

namespace omniplan {

std::vector<Eigen::Vector2d> obstacleCentres(const Map& map) {
  std::vector<Eigen::Vector2d> centres;
  for (const CircleObstacle& c : map.circles) centres.push_back(c.center);
  for (const BoxObstacle& b : map.boxes) centres.push_back(0.5 * (b.min + b.max));
  for (const PolygonObstacle& p : map.polygons) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& v : p.vertices) sum += v;
    centres.push_back(sum / static_cast<double>(std::max<std::size_t>(1, p.vertices.size())));
  }
  return centres;
}

int windingNumber(const std::vector<Eigen::Vector2d>& route, const Eigen::Vector2d& point) {
  if (route.size() < 2) return 0;
  // Sum of the signed angles each edge subtends at `point` (each in (−π, π]), the closing edge
  // included: a multiple of 2π unless the loop passes through `point`.
  double angle = 0;
  auto subtend = [&point](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector2d u = a - point, v = b - point;
    return std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v));
  };
  for (std::size_t k = 1; k < route.size(); ++k) angle += subtend(route[k - 1], route[k]);
  angle += subtend(route.back(), route.front());
  return static_cast<int>(std::lround(angle / (2 * kPi)));
}

std::string homotopySignature(const std::vector<Eigen::Vector2d>& route,
                              const std::vector<Eigen::Vector2d>& centres) {
  std::string text;
  for (std::size_t j = 0; j < centres.size(); ++j) {
    const int w = windingNumber(route, centres[j]);
    if (j > 0) text += ',';
    text += (w > 0 ? "+" : "") + std::to_string(w);
  }
  return text;
}

}  // namespace omniplan
