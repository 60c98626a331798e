// The obstacle families of the generated maps: cylinder fields and box-and-polygon fields.
#include <fmt/core.h>
#include <algorithm>
#include <array>
#include <cmath>

#include "map_families.hpp"

namespace omniplan::bench {

double millimetres(double value) {
  return std::round(value * 1000) / 1000;
}

nlohmann::json startAt(double x, double y) {
  return {{"x", millimetres(x)}, {"y", millimetres(y)}, {"theta", 0}, {"v", {0, 0, 0}}};
}

nlohmann::json goalAt(double x, double y) {
  return {{"x", millimetres(x)},       {"y", millimetres(y)},    {"theta", 0},
          {"position_tolerance", 0.1}, {"theta_tolerance", 0.2}, {"stop", true}};
}

nlohmann::json generatedLimits() {
  return {{"voltage", 44}, {"reaction_margin", 1.0}, {"friction", 1.0}};
}

namespace {

// The field's grid of cells and the cellular automaton that turns noise into caves.
constexpr int kColumns = 16, kRows = 10;
constexpr double kCell = 0.5;  // m: one cylinder per occupied cell

using Cells = std::array<std::array<bool, kColumns>, kRows>;

// One step of the 4-5 rule: a cell is occupied when at least 5 of its 8 neighbours are, or when it
// is and at least 4 are (outside the grid counts as free). Isolated cylinders vanish and clusters
// grow into walls, so the field has passages and dead ends rather than uniform clutter.
Cells smooth(const Cells& cells) {
  Cells next{};
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kColumns; ++c) {
      int neighbours = 0;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if ((dr != 0 || dc != 0) && rr >= 0 && rr < kRows && cc >= 0 && cc < kColumns)
            neighbours += cells[rr][cc] ? 1 : 0;
        }
      next[r][c] = neighbours >= 5 || (cells[r][c] && neighbours >= 4);
    }
  return next;
}

nlohmann::json circleJson(double x, double y, double radius) {
  return {{"type", "circle"},
          {"center", {millimetres(x), millimetres(y)}},
          {"radius", millimetres(radius)}};
}

// Counterclockwise convex hull (Andrew's monotone chain), collinear points dropped.
std::vector<std::array<double, 2>> convexHull(std::vector<std::array<double, 2>> points) {
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  auto cross = [](const auto& o, const auto& a, const auto& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  std::vector<std::array<double, 2>> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {  // lower chain
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

}  // namespace

Candidate cylinderField(Random& random, const std::string& name, double /*footprint_radius*/) {
  // Noise of 40-50 % then 1-3 smoothing steps: from ~10 scattered clusters to ~45 cylinders
  // in walls (the spread is the set's range of difficulty).
  const double fill = millimetres(random.uniform(0.40, 0.50));
  const int steps = random.integer(1, 3);
  Cells cells{};
  for (auto& row : cells)
    for (auto& cell : row) cell = random.chance(fill);
  for (int s = 0; s < steps; ++s) cells = smooth(cells);
  Candidate candidate;
  nlohmann::json obstacles = nlohmann::json::array();
  for (int r = 0; r < kRows; ++r)
    for (int c = 2; c < kColumns - 2; ++c) {             // the first and last metre stay clear
      const double radius = random.uniform(0.15, 0.22);  // neighbours' gap < any footprint
      if (cells[r][c])
        obstacles.push_back(circleJson((c + 0.5) * kCell, (r + 0.5) * kCell, radius));
    }
  candidate.obstacles = obstacles.size();
  const double height = kRows * kCell, width = kColumns * kCell;
  candidate.map = {
      {"name", name},
      {"description",
       fmt::format("Cylinder field: a cellular automaton on {} x {} cells of {} m (fill {}, {} "
                   "smoothing steps), {} cylinders (omniplan generate cylinders).",
                   kColumns, kRows, kCell, fill, steps, obstacles.size())},
      {"bounds", {{"x", {0, width}}, {"y", {0, height}}}},
      {"obstacles", obstacles},
      {"start", startAt(0.5, random.uniform(0.5, height - 0.5))},
      {"goal", goalAt(width - 0.5, random.uniform(0.5, height - 0.5))},
      {"limits", generatedLimits()}};
  return candidate;
}

Candidate boxField(Random& random, const std::string& name, double footprint_radius) {
  constexpr double width = 10, height = 6;
  const std::array<double, 2> start = {0.6, millimetres(random.uniform(1, height - 1))};
  const std::array<double, 2> goal = {width - 0.6, millimetres(random.uniform(1, height - 1))};
  const int count = random.integer(10, 16);
  nlohmann::json obstacles = nlohmann::json::array();
  int boxes = 0, polygons = 0;
  for (int k = 0; k < count; ++k) {
    // Centres away from the start and the goal, so that neither is boxed in from the first step.
    const double reach = 0.6 * std::sqrt(2.0) + footprint_radius + 0.3;
    double x = 0, y = 0;
    for (int tries = 0; tries < 50; ++tries) {
      x = random.uniform(1.5, width - 1.5);
      y = random.uniform(0.5, height - 0.5);
      if (std::hypot(x - start[0], y - start[1]) > reach &&
          std::hypot(x - goal[0], y - goal[1]) > reach)
        break;
    }
    if (random.chance(0.5)) {
      const double hx = random.uniform(0.15, 0.6), hy = random.uniform(0.15, 0.6);
      obstacles.push_back({{"type", "box"},
                           {"min", {millimetres(x - hx), millimetres(y - hy)}},
                           {"max", {millimetres(x + hx), millimetres(y + hy)}}});
      ++boxes;
      continue;
    }
    std::vector<std::array<double, 2>> points;
    const int corners = random.integer(4, 6);
    for (int i = 0; i < corners; ++i) {
      const double angle = random.uniform(0, 2 * M_PI), radius = random.uniform(0.3, 0.6);
      points.push_back(
          {millimetres(x + radius * std::cos(angle)), millimetres(y + radius * std::sin(angle))});
    }
    const auto hull = convexHull(points);
    if (hull.size() < 3) continue;
    nlohmann::json vertices = nlohmann::json::array();
    for (const auto& p : hull) vertices.push_back({p[0], p[1]});
    obstacles.push_back({{"type", "polygon"}, {"vertices", vertices}});
    ++polygons;
  }
  Candidate candidate;
  candidate.obstacles = obstacles.size();
  candidate.map = {{"name", name},
                   {"description", fmt::format("Random field: {} boxes and {} convex polygons "
                                               "(omniplan generate boxes).",
                                               boxes, polygons)},
                   {"bounds", {{"x", {0, width}}, {"y", {0, height}}}},
                   {"obstacles", obstacles},
                   {"start", startAt(start[0], start[1])},
                   {"goal", goalAt(goal[0], goal[1])},
                   {"limits", generatedLimits()}};
  return candidate;
}

}  // namespace omniplan::bench
