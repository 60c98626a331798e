// The occupancy-grid distance field: node values against a brute-force distance to every cell
// square, the spline's error bound and S ≤ D at random points, gradient and Hessian against
// central differences, why the bound is subtracted, and queries outside the grid.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "omniplan/constraints/distance_field.hpp"

using namespace omniplan;
using Eigen::Matrix2d;
using Eigen::Vector2d;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMargin = DistanceField::kMarginNodes;

struct Grid {
  int width = 0, height = 0;
  double resolution_m = 1;
  Vector2d origin_m = Vector2d::Zero();
  std::vector<std::uint8_t> blocked;  // row-major, row 0 at the bottom
  bool at(int cx, int cy) const { return blocked[static_cast<std::size_t>(cy) * width + cx] != 0; }
  DistanceField field() const {
    return DistanceField(width, height, resolution_m, origin_m, blocked);
  }
};

Grid emptyGrid(int width, int height, double resolution_m, Vector2d origin_m) {
  return {width, height, resolution_m, origin_m,
          std::vector<std::uint8_t>(static_cast<std::size_t>(width) * height, 0)};
}

// Each cell blocked with probability `density`, then `rectangles` random blocked rectangles.
Grid randomGrid(std::mt19937& rng, int width, int height, double density, int rectangles) {
  std::uniform_real_distribution<double> unit(0, 1), resolution(0.02, 0.3), offset(-5, 5);
  Grid g = emptyGrid(width, height, resolution(rng), Vector2d(offset(rng), offset(rng)));
  for (auto& cell : g.blocked) cell = unit(rng) < density;
  std::uniform_int_distribution<int> x(0, width - 1), y(0, height - 1), size(1, 6);
  for (int r = 0; r < rectangles; ++r) {
    const int x0 = x(rng), y0 = y(rng), w = size(rng), h = size(rng);
    for (int cy = y0; cy < std::min(height, y0 + h); ++cy)
      for (int cx = x0; cx < std::min(width, x0 + w); ++cx)
        g.blocked[static_cast<std::size_t>(cy) * width + cx] = 1;
  }
  return g;
}

// Squared distance from (x, y) to the square [x0, x0 + h] × [y0, y0 + h].
double squaredDistanceToSquare(double x, double y, double x0, double y0, double h) {
  const double dx = std::max({x0 - x, x - (x0 + h), 0.0});
  const double dy = std::max({y0 - y, y - (y0 + h), 0.0});
  return dx * dx + dy * dy;
}

// The signed distance by definition: distance to the union of the blocked squares and the
// outside of the grid's rectangle; inside that union, minus the distance to the free squares.
double bruteSignedDistance(const Grid& g, const Vector2d& p) {
  const double h = g.resolution_m;
  const Vector2d lo = g.origin_m, hi = g.origin_m + h * Vector2d(g.width, g.height);
  double to_blocked = 0, to_free = kInf;  // squared
  if ((p.array() > lo.array()).all() && (p.array() < hi.array()).all()) {
    const double wall = std::min((p - lo).minCoeff(), (hi - p).minCoeff());
    to_blocked = wall * wall;
  }
  for (int cy = 0; cy < g.height; ++cy) {
    const double y0 = g.origin_m.y() + h * cy;
    for (int cx = 0; cx < g.width; ++cx) {
      const double d = squaredDistanceToSquare(p.x(), p.y(), g.origin_m.x() + h * cx, y0, h);
      double& target = g.at(cx, cy) ? to_blocked : to_free;
      target = std::min(target, d);
    }
  }
  return to_blocked > 0 ? std::sqrt(to_blocked) : -std::sqrt(to_free);
}

void checkNodesAgainstBruteForce(const Grid& g) {
  const DistanceField field = g.field();
  for (int j = -kMargin; j <= g.height + kMargin; ++j)
    for (int i = -kMargin; i <= g.width + kMargin; ++i) {
      const Vector2d node = g.origin_m + g.resolution_m * Vector2d(i, j);
      const double expected = bruteSignedDistance(g, node), got = field.nodeDistance(i, j);
      INFO(g.width << " x " << g.height << " grid, node (" << i << ", " << j << "): got " << got
                   << ", brute force " << expected);
      if (expected == -kInf) {
        REQUIRE(got == -kInf);
      } else {
        REQUIRE(std::abs(got - expected) <= 1e-12 * (1 + std::abs(expected)));
      }
    }
}

// Central differences of the value (for the gradient) and of the gradient (for the Hessian).
void checkDerivatives(const DistanceField& field, const Vector2d& p) {
  const double step_m = 1e-6 * field.resolution();
  const FieldValue at = field.value(p);
  Vector2d gradient;
  Matrix2d hessian;
  for (int k = 0; k < 2; ++k) {
    const Vector2d e = Vector2d::Unit(k) * step_m;
    const FieldValue plus = field.value(p + e), minus = field.value(p - e);
    gradient(k) = (plus.value - minus.value) / (2 * step_m);
    hessian.col(k) = (plus.gradient - minus.gradient) / (2 * step_m);
  }
  INFO("p = (" << p.transpose() << "): gradient " << at.gradient.transpose() << " vs "
               << gradient.transpose() << "; Hessian\n"
               << at.hessian << "\nvs\n"
               << hessian);
  REQUIRE((at.gradient - gradient).cwiseAbs().maxCoeff() <= 1e-6 * (1 + at.gradient.norm()));
  REQUIRE((at.hessian - hessian).cwiseAbs().maxCoeff() <=
          1e-5 * (1 / field.resolution() + at.hessian.cwiseAbs().maxCoeff()));
  REQUIRE(std::abs(at.hessian(0, 1) - at.hessian(1, 0)) <= 1e-12 * at.hessian.norm());
}

}  // namespace

TEST_CASE("cubic B-spline weights: a partition of unity that reproduces lines, moment 1/3",
          "[constraints][distance_field]") {
  // An independent formula: the centred cubic B-spline, evaluated at the distance to each node.
  const auto centred = [](double x) {
    x = std::abs(x);
    return x < 1 ? 2.0 / 3 - x * x + 0.5 * x * x * x : x < 2 ? (2 - x) * (2 - x) * (2 - x) / 6 : 0;
  };
  for (int s = 0; s <= 256; ++s) {
    const double u = s / 256.0;
    const CubicBSplineWeights w = cubicBSplineWeights(u);
    double sum = 0, first_moment = 0, second_moment = 0, d_sum = 0, d_moment = 0, dd_sum = 0,
           dd_moment = 0;
    for (int k = 0; k < 4; ++k) {
      const double node = k - 1;
      INFO("u = " << u << ", node " << node);
      REQUIRE(w.value[k] >= 0);
      REQUIRE(w.value[k] == Approx(centred(u - node)).margin(1e-15));
      sum += w.value[k];
      first_moment += w.value[k] * node;
      second_moment += w.value[k] * (node - u) * (node - u);
      d_sum += w.first[k];
      d_moment += w.first[k] * node;
      dd_sum += w.second[k];
      dd_moment += w.second[k] * node;
    }
    INFO("u = " << u);
    REQUIRE(sum == Approx(1).margin(1e-15));
    REQUIRE(first_moment == Approx(u).margin(1e-15));         // Σ B(u − k) k = u
    REQUIRE(second_moment == Approx(1.0 / 3).margin(1e-15));  // the bound's h²/3 per axis
    REQUIRE(d_sum == Approx(0).margin(1e-15));
    REQUIRE(d_moment == Approx(1).margin(1e-15));
    REQUIRE(dd_sum == Approx(0).margin(1e-15));
    REQUIRE(dd_moment == Approx(0).margin(1e-15));
  }
  // The derivative weights are the derivatives of the weights (central differences).
  const double du = 1e-6;
  for (double u : {0.1, 0.37, 0.5, 0.91}) {
    const CubicBSplineWeights w = cubicBSplineWeights(u), up = cubicBSplineWeights(u + du),
                              down = cubicBSplineWeights(u - du);
    for (int k = 0; k < 4; ++k) {
      CHECK(w.first[k] == Approx((up.value[k] - down.value[k]) / (2 * du)).margin(1e-8));
      CHECK(w.second[k] == Approx((up.first[k] - down.first[k]) / (2 * du)).margin(1e-8));
    }
  }
}

TEST_CASE("node distances equal a brute-force distance to the cell squares",
          "[constraints][distance_field]") {
  std::mt19937 rng(17);
  for (int seed = 0; seed < 6; ++seed) {
    std::uniform_int_distribution<int> width(1, 40), height(1, 30);
    const int w = width(rng), h = height(rng);
    checkNodesAgainstBruteForce(randomGrid(rng, w, h, 0.1 * seed, seed % 3 * 4));
  }
  checkNodesAgainstBruteForce(randomGrid(rng, 40, 30, 0.05, 12));
  checkNodesAgainstBruteForce(emptyGrid(7, 5, 0.1, Vector2d(1, -2)));      // all free
  checkNodesAgainstBruteForce(emptyGrid(1, 1, 0.5, Vector2d(0, 0)));       // one free cell
  checkNodesAgainstBruteForce(emptyGrid(13, 1, 0.25, Vector2d(-3, 0.5)));  // one row
  Grid blocked = emptyGrid(6, 4, 0.2, Vector2d(0, 0));
  blocked.blocked.assign(blocked.blocked.size(), 1);
  checkNodesAgainstBruteForce(blocked);  // all blocked: −∞ everywhere
  Grid lone = emptyGrid(9, 7, 0.1, Vector2d(0, 0));
  lone.blocked[3 * 9 + 4] = 1;
  checkNodesAgainstBruteForce(lone);
  Grid one_blocked = emptyGrid(1, 1, 0.3, Vector2d(2, 2));
  one_blocked.blocked[0] = 1;
  checkNodesAgainstBruteForce(one_blocked);
}

TEST_CASE("the spline is within errorBound of the exact distance and S is below it",
          "[constraints][distance_field]") {
  std::mt19937 rng(23);
  Grid g = randomGrid(rng, 16, 12, 0.15, 4);
  g.resolution_m = 0.07;
  g.origin_m = Vector2d(-1.3, 2.1);
  const DistanceField field = g.field();
  const double bound_m = field.errorBound();
  CHECK(bound_m >= g.resolution_m * std::sqrt(2.0 / 3));
  CHECK(bound_m <= g.resolution_m * std::sqrt(2.0 / 3) * (1 + 1e-9));
  const Vector2d lo = field.splineMin(), hi = field.splineMax();
  std::uniform_real_distribution<double> x(lo.x(), hi.x()), y(lo.y(), hi.y());
  int too_far = 0, above = 0;
  double worst_ratio = 0;
  Vector2d worst_p = Vector2d::Zero();
  for (int k = 0; k < 100000; ++k) {
    const Vector2d p(x(rng), y(rng));
    const double S = field.value(p).value, B = S + bound_m, D = bruteSignedDistance(g, p);
    too_far += std::abs(B - D) > bound_m;
    above += S > D;
    if (std::abs(B - D) / bound_m > worst_ratio) {
      worst_ratio = std::abs(B - D) / bound_m;
      worst_p = p;
    }
  }
  INFO("worst |B - D| / bound = " << worst_ratio << " at (" << worst_p.transpose() << ")");
  CHECK(too_far == 0);
  CHECK(above == 0);
  CHECK(worst_ratio > 0.3);  // the points reach where the bound matters
}

TEST_CASE("gradient and Hessian match central differences", "[constraints][distance_field]") {
  std::mt19937 rng(29);
  Grid g = randomGrid(rng, 20, 15, 0.1, 5);
  g.resolution_m = 0.05;
  g.origin_m = Vector2d(0.3, -0.7);
  const DistanceField field = g.field();
  const Vector2d lo = field.splineMin(), hi = field.splineMax();
  const double edge_m = 1e-3;  // away from the kink at the spline rectangle's edge
  std::uniform_real_distribution<double> x(lo.x() + edge_m, hi.x() - edge_m),
      y(lo.y() + edge_m, hi.y() - edge_m);
  for (int k = 0; k < 300; ++k) checkDerivatives(field, Vector2d(x(rng), y(rng)));
  // Beyond the rectangle: S(q) − |p − q|, smooth away from the edges' lines (each of the 8
  // regions around the rectangle, at random distances).
  std::uniform_real_distribution<double> unit(0, 1), beyond(edge_m, 0.5);
  for (int k = 0; k < 200; ++k) {
    Vector2d p;
    for (int axis = 0; axis < 2; ++axis) {
      const double side = unit(rng);
      p(axis) = side < 1.0 / 3 ? lo(axis) - beyond(rng)
                : side < 2.0 / 3
                    ? lo(axis) + edge_m + unit(rng) * (hi(axis) - lo(axis) - 2 * edge_m)
                    : hi(axis) + beyond(rng);
    }
    checkDerivatives(field, p);
  }
}

TEST_CASE("a lone blocked cell: the raw spline calls its centre clear, S refuses it",
          "[constraints][distance_field]") {
  Grid g = emptyGrid(9, 9, 0.1, Vector2d(0, 0));
  g.blocked[4 * 9 + 4] = 1;
  const DistanceField field = g.field();
  const Vector2d centre(0.45, 0.45);
  const double S = field.value(centre).value, B = S + field.errorBound();
  CHECK(bruteSignedDistance(g, centre) == Approx(-0.05));
  // B = h·(8·23 + 4·√2)/48² at a cell centre with zero corners, distance-h edge neighbours and
  // distance-√2·h diagonal ones (the weights at u = 1/2 are 1/48, 23/48, 23/48, 1/48).
  CHECK(B == Approx(0.1 * (8 * 23 + 4 * std::sqrt(2.0)) / (48 * 48)).epsilon(1e-12));
  CHECK(B > 0);  // the spline alone would let a point inside the obstacle through
  CHECK(S < 0);
  CHECK(S <= -0.05);  // and S is below the true D
}

TEST_CASE("outside the grid counts as blocked", "[constraints][distance_field]") {
  const Grid g = emptyGrid(10, 8, 0.2, Vector2d(-1, -0.8));  // all free inside
  const DistanceField field = g.field();
  const Vector2d lo = g.origin_m, hi = g.origin_m + Vector2d(2, 1.6);
  CHECK(field.value(0.5 * (lo + hi)).value > 0.5);  // the centre is clear: 0.8 m to the edge
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> unit(0, 1), far(0, 30);
  for (int k = 0; k < 2000; ++k) {
    // On an edge of the rectangle, or outside it at up to 30 m.
    Vector2d p(lo.x() + unit(rng) * (hi.x() - lo.x()), lo.y() + unit(rng) * (hi.y() - lo.y()));
    const int axis = k % 2;
    p(axis) = (k / 2) % 2 ? lo(axis) - far(rng) * (k % 5 != 0) : hi(axis) + far(rng);
    const FieldValue f = field.value(p);
    const double D = bruteSignedDistance(g, p);
    INFO("p = (" << p.transpose() << "): S = " << f.value << ", D = " << D);
    REQUIRE(D <= 0);
    REQUIRE(f.value < 0);
    REQUIRE(f.value <= D);
    REQUIRE(f.gradient.allFinite());
    REQUIRE(f.gradient.norm() <= 1.5);
  }
  for (const Vector2d& p : {Vector2d(1e6, 0), Vector2d(-1e6, -1e6), Vector2d(0, 1e15)}) {
    const double S = field.value(p).value;
    CHECK(S < 0);
    CHECK(S <= bruteSignedDistance(g, p));
  }
  CHECK(field.value(Vector2d(kInf, 0)).value == -kInf);
  CHECK(std::isnan(field.value(Vector2d(std::nan(""), 0)).value));
}

TEST_CASE("an all-blocked grid is -inf everywhere", "[constraints][distance_field]") {
  Grid g = emptyGrid(5, 4, 0.1, Vector2d(0, 0));
  g.blocked.assign(g.blocked.size(), 1);
  const DistanceField field = g.field();
  CHECK(field.value(Vector2d(0.25, 0.2)).value == -kInf);
  CHECK(field.nodeDistance(2, 2) == -kInf);
}

TEST_CASE("distance field inputs are checked", "[constraints][distance_field]") {
  const std::vector<std::uint8_t> four(4, 0);
  CHECK_THROWS_AS(DistanceField(2, 2, 0.1, Vector2d(0, 0), std::vector<std::uint8_t>(3, 0)),
                  std::invalid_argument);
  CHECK_THROWS_AS(DistanceField(0, 4, 0.1, Vector2d(0, 0), {}), std::invalid_argument);
  CHECK_THROWS_AS(DistanceField(2, 2, 0.0, Vector2d(0, 0), four), std::invalid_argument);
  CHECK_THROWS_AS(DistanceField(2, 2, std::nan(""), Vector2d(0, 0), four), std::invalid_argument);
  CHECK_THROWS_AS(DistanceField(2, 2, 0.1, Vector2d(kInf, 0), four), std::invalid_argument);
  const DistanceField field(2, 2, 0.1, Vector2d(0, 0), four);
  CHECK_NOTHROW(field.nodeDistance(-kMargin, 2 + kMargin));
  CHECK_THROWS_AS(field.nodeDistance(-kMargin - 1, 0), std::out_of_range);
  CHECK_THROWS_AS(field.nodeDistance(0, 2 + kMargin + 1), std::out_of_range);
}
