// Footprint clearance: signed distances checked against a brute-force distance to densely sampled
// boundaries (sign from an independent inside test), gradients against finite differences.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "omniplan/constraints/clearance.hpp"

using namespace omniplan;
using Eigen::Vector2d;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Boundary samples spaced ≤ `spacing` along a closed polyline.
std::vector<Vector2d> samplePolyline(const std::vector<Vector2d>& corners, double spacing) {
  std::vector<Vector2d> out;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Vector2d a = corners[i], b = corners[(i + 1) % corners.size()];
    const int n = static_cast<int>(std::ceil((b - a).norm() / spacing));
    for (int k = 0; k < n; ++k) out.push_back(a + (b - a) * (double(k) / n));
  }
  return out;
}

std::vector<Vector2d> sampleCircle(const CircleObstacle& c, double spacing) {
  std::vector<Vector2d> out;
  const int n = static_cast<int>(std::ceil(2 * kPi * c.radius / spacing));
  for (int k = 0; k < n; ++k) {
    const double a = 2 * kPi * k / n;
    out.push_back(c.center + c.radius * Vector2d(std::cos(a), std::sin(a)));
  }
  return out;
}

double bruteDistance(const std::vector<Vector2d>& boundary, const Vector2d& p) {
  double best = INFINITY;
  for (const Vector2d& q : boundary) best = std::min(best, (p - q).norm());
  return best;
}

// Inside test by the sign of every edge's cross product (independent of the implementation).
bool insideConvex(const std::vector<Vector2d>& ccw, const Vector2d& p) {
  for (std::size_t i = 0; i < ccw.size(); ++i) {
    const Vector2d e = ccw[(i + 1) % ccw.size()] - ccw[i], d = p - ccw[i];
    if (e(0) * d(1) - e(1) * d(0) < 0) return false;
  }
  return true;
}

using Field = std::function<ClearanceValue(const Vector2d&)>;

// Compares the gradient with central differences wherever the function is smooth at p (the
// one-sided differences agree); returns false when p was skipped as a kink.
bool checkGradient(const Field& f, const Vector2d& p) {
  const double h = 1e-6;
  const ClearanceValue at = f(p);
  for (int k = 0; k < 2; ++k) {
    const Vector2d e = Vector2d::Unit(k) * h;
    const double fwd = (f(p + e).value - at.value) / h;
    const double bwd = (at.value - f(p - e).value) / h;
    if (std::abs(fwd - bwd) > 1e-4) return false;
  }
  for (int k = 0; k < 2; ++k) {
    const Vector2d e = Vector2d::Unit(k) * h;
    const double central = (f(p + e).value - f(p - e).value) / (2 * h);
    INFO("p = (" << p.transpose() << "), component " << k);
    REQUIRE(at.gradient(k) == Approx(central).margin(1e-6));
  }
  return true;
}

struct Shape {
  const char* name;
  Field distance;
  std::vector<Vector2d> boundary;
  std::function<bool(const Vector2d&)> inside;
};

void checkShape(const Shape& shape, std::mt19937& rng, double spacing) {
  std::uniform_real_distribution<double> coord(-3, 3);
  int skipped = 0;
  const int trials = 2000;
  int inside_count = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const Vector2d p(coord(rng), coord(rng));
    const ClearanceValue got = shape.distance(p);
    const double brute = bruteDistance(shape.boundary, p);
    const bool inside = shape.inside(p);
    inside_count += inside;
    INFO(shape.name << " at (" << p.transpose() << "): got " << got.value << ", brute " << brute
                    << (inside ? " inside" : " outside"));
    // Sampling overestimates the distance by at most spacing/2 (chord sagitta is smaller).
    REQUIRE(std::abs(got.value) <= brute + 1e-12);
    REQUIRE(std::abs(got.value) >= brute - spacing);
    if (brute > spacing) REQUIRE((got.value < 0) == inside);
    REQUIRE(got.gradient.norm() == Approx(1.0).epsilon(1e-12));  // an SDF has |∇d| = 1
    if (!checkGradient(shape.distance, p)) ++skipped;
  }
  CHECK(inside_count > 20);       // the random points test both sides
  CHECK(skipped < trials / 100);  // kinks (medial axis) are rare
}

}  // namespace

TEST_CASE("signed distance of circle, box and convex polygon vs brute force", "[clearance]") {
  std::mt19937 rng(7);
  const double spacing = 2e-4;
  const CircleObstacle circle{Vector2d(0.3, -0.2), 1.1};
  const BoxObstacle box{Vector2d(-1.0, -0.5), Vector2d(1.5, 0.7)};
  const PolygonObstacle polygon{{Vector2d(-1, -1), Vector2d(1.5, -0.8), Vector2d(2, 0.5),
                                 Vector2d(0.2, 1.6), Vector2d(-1.2, 0.4)}};
  const PolygonObstacle triangle{{Vector2d(0, 0), Vector2d(1, 0), Vector2d(0.5, 1)}};
  const std::vector<Vector2d> box_corners{box.min, Vector2d(box.max(0), box.min(1)), box.max,
                                          Vector2d(box.min(0), box.max(1))};
  const std::vector<Shape> shapes{
      {"circle", [&](const Vector2d& p) { return signedDistance(circle, p); },
       sampleCircle(circle, spacing),
       [&](const Vector2d& p) { return (p - circle.center).norm() < circle.radius; }},
      {"box", [&](const Vector2d& p) { return signedDistance(box, p); },
       samplePolyline(box_corners, spacing),
       [&](const Vector2d& p) {
         return (p.array() > box.min.array()).all() && (p.array() < box.max.array()).all();
       }},
      {"pentagon", [&](const Vector2d& p) { return signedDistance(polygon, p); },
       samplePolyline(polygon.vertices, spacing),
       [&](const Vector2d& p) { return insideConvex(polygon.vertices, p); }},
      {"triangle", [&](const Vector2d& p) { return signedDistance(triangle, p); },
       samplePolyline(triangle.vertices, spacing),
       [&](const Vector2d& p) { return insideConvex(triangle.vertices, p); }},
  };
  for (const Shape& s : shapes) checkShape(s, rng, spacing);
}

TEST_CASE("a box and the same rectangle as a polygon agree", "[clearance]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coord(-2, 2);
  const BoxObstacle box{Vector2d(-0.4, -1), Vector2d(0.9, 0.3)};
  const PolygonObstacle rect{
      {box.min, Vector2d(box.max(0), box.min(1)), box.max, Vector2d(box.min(0), box.max(1))}};
  for (int k = 0; k < 1000; ++k) {
    const Vector2d p(coord(rng), coord(rng));
    REQUIRE(signedDistance(box, p).value == Approx(signedDistance(rect, p).value).margin(1e-12));
  }
}

TEST_CASE("clearance condition: minimum over obstacles and walls minus the footprint",
          "[clearance]") {
  const double radius = 0.2;
  const std::vector<CircleObstacle> circles{{Vector2d(3, 0.5), 0.4}};
  const std::vector<BoxObstacle> boxes{{Vector2d(5, -3), Vector2d(5.5, 0.5)}};
  const std::vector<PolygonObstacle> polygons{{{Vector2d(7, 1), Vector2d(8, 1), Vector2d(7.5, 2)}}};
  const Vector2d lo(0, -3), hi(12, 3);
  const ClearanceCondition condition(radius, circles, boxes, polygons, lo, hi);

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-0.5, 12.5), uy(-3.5, 3.5);
  int skipped = 0;
  for (int k = 0; k < 3000; ++k) {
    const Vector2d p(ux(rng), uy(rng));
    // Independent: walls as the four half-plane distances, obstacles by their own distances.
    const double walls = std::min({p(0) - lo(0), hi(0) - p(0), p(1) - lo(1), hi(1) - p(1)});
    const double obstacles =
        std::min({signedDistance(circles[0], p).value, signedDistance(boxes[0], p).value,
                  signedDistance(polygons[0], p).value});
    const ClearanceValue got = condition.value(p);
    REQUIRE(got.value == Approx(std::min(walls, obstacles) - radius).margin(1e-12));
    REQUIRE(condition.boundsValue(p).value == Approx(walls - radius).margin(1e-12));
    REQUIRE(condition.obstacleValue(p).value == Approx(obstacles - radius).margin(1e-12));
    REQUIRE(condition.holds(p) == (std::min(walls, obstacles) >= radius));
    if (!checkGradient([&](const Vector2d& q) { return condition.value(q); }, p)) ++skipped;
  }
  CHECK(skipped < 30);
}

TEST_CASE("clearance condition without obstacles is the walls alone", "[clearance]") {
  const ClearanceCondition condition(0.25, {}, {}, {}, Vector2d(0, 0), Vector2d(4, 2));
  REQUIRE(condition.value(Vector2d(1, 1)).value == Approx(0.75));
  REQUIRE(condition.value(Vector2d(3.9, 1)).value == Approx(-0.15));
  REQUIRE(condition.value(Vector2d(3.9, 1)).gradient.isApprox(Vector2d(-1, 0)));
  REQUIRE(std::isinf(condition.obstacleValue(Vector2d(1, 1)).value));
}
