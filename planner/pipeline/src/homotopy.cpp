// Homotopy signatures of routes (docs/planning.md §3.2).
#include "omniplan/planner/homotopy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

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
  if (map.grid && map.grid->component_points)
    centres.insert(centres.end(), map.grid->component_points->begin(),
                   map.grid->component_points->end());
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
  if (centres.empty()) return "";
  std::string text;
  for (std::size_t j = 0; j < centres.size(); ++j) {
    const int w = windingNumber(route, centres[j]);
    if (w == 0) continue;
    if (!text.empty()) text += ' ';
    text += (w > 0 ? "+" : "") + std::to_string(w) + "@" + std::to_string(j);
  }
  return text.empty() ? "0" : text;
}

std::string shortSignature(const std::string& signature, std::size_t max_entries) {
  if (signature.empty() || signature == "0") return signature;
  const std::size_t entries =
      1 + static_cast<std::size_t>(std::count(signature.begin(), signature.end(), ' '));
  if (entries <= max_entries) return signature;
  // 32-bit FNV-1a, xor-folded to 24 bits: six hex digits, fixed by the text alone.
  std::uint32_t hash = 2166136261u;
  for (const char c : signature) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 16777619u;
  }
  hash = (hash >> 24) ^ (hash & 0xffffffu);
  char digits[7];
  std::snprintf(digits, sizeof digits, "%06x", static_cast<unsigned>(hash));
  return std::to_string(entries) + " obstacles #" + digits;
}

}  // namespace omniplan
