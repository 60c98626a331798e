#include "omniplan/constraints/distance_field.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace omniplan {

using Eigen::Matrix2d;
using Eigen::Vector2d;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxCellsPerSide = 1 << 20;

// The lower envelope of the parabolas (q − v)² + f(v) over the finite f(v) (Felzenszwalb &
// Huttenlocher, "Distance Transforms of Sampled Functions", 2012): d[q] = min_v (q − v)² + f(v),
// +∞ when every f is +∞. v (n ints) and z (n + 1 doubles) are scratch. f holds integers below
// 2^53, so every value is exact; the breakpoints z are rationals far enough apart (≥ 1/(4n²))
// that double rounding cannot reorder them.
void lowerEnvelope(const double* f, int n, int* v, double* z, double* d) {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == kInf) continue;
    double s = -kInf;
    while (k >= 0) {
      s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * (q - v[k]));
      if (s > z[k]) break;
      --k;  // parabola v[k] is nowhere lowest
    }
    if (k < 0) s = -kInf;
    ++k;
    v[k] = q;
    z[k] = s;
  }
  if (k < 0) {
    std::fill(d, d + n, kInf);
    return;
  }
  z[k + 1] = kInf;
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    const double dq = q - v[j];
    d[q] = dq * dq + f[v[j]];
  }
}

// Squared Euclidean distance, in lattice units, from every node of an nx × ny lattice (row-major)
// to the nearest site (site[k] != 0); +∞ everywhere when there is none. Two passes: the distance
// along each column (a forward and a backward sweep over rows, contiguous in memory), then the
// lower envelope along each row.
std::vector<double> squaredDistanceToSites(const std::vector<std::uint8_t>& site, int nx, int ny) {
  constexpr int kNone = std::numeric_limits<int>::max();
  const std::size_t stride = static_cast<std::size_t>(nx);
  std::vector<int> column(stride * ny);
  for (int b = 0; b < ny; ++b) {
    int* row = column.data() + b * stride;
    const std::uint8_t* s = site.data() + b * stride;
    for (int a = 0; a < nx; ++a) {
      const int below = b > 0 ? row[a - nx] : kNone;
      row[a] = s[a] ? 0 : below == kNone ? kNone : below + 1;
    }
  }
  for (int b = ny - 2; b >= 0; --b) {
    int* row = column.data() + b * stride;
    for (int a = 0; a < nx; ++a) {
      const int above = row[a + nx];
      if (above != kNone) row[a] = std::min(row[a], above + 1);
    }
  }
  std::vector<double> out(stride * ny), f(stride), z(stride + 1);
  std::vector<int> v(stride);
  for (int b = 0; b < ny; ++b) {
    const int* c = column.data() + b * stride;
    for (int a = 0; a < nx; ++a) f[a] = c[a] == kNone ? kInf : double(c[a]) * c[a];
    lowerEnvelope(f.data(), nx, v.data(), z.data(), out.data() + b * stride);
  }
  return out;
}

void checkInputs(int width, int height, double resolution_m, const Vector2d& origin_m,
                 std::size_t blocked_size) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("DistanceField: " + what);
  };
  if (width < 1 || height < 1 || width > kMaxCellsPerSide || height > kMaxCellsPerSide)
    fail("width and height must be in [1, " + std::to_string(kMaxCellsPerSide) + "], got " +
         std::to_string(width) + " x " + std::to_string(height));
  if (!(resolution_m > 0) || !std::isfinite(resolution_m))
    fail("resolution must be finite and > 0, got " + std::to_string(resolution_m));
  if (!origin_m.allFinite()) fail("origin must be finite");
  if (blocked_size != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    fail("blocked has " + std::to_string(blocked_size) + " entries, width * height = " +
         std::to_string(static_cast<std::size_t>(width) * static_cast<std::size_t>(height)));
}

}  // namespace

CubicBSplineWeights cubicBSplineWeights(double u) {
  const double v = 1 - u, u2 = u * u, u3 = u2 * u;
  CubicBSplineWeights w;
  w.value[0] = v * v * v / 6;
  w.value[1] = (3 * u3 - 6 * u2 + 4) / 6;
  w.value[2] = (-3 * u3 + 3 * u2 + 3 * u + 1) / 6;
  w.value[3] = u3 / 6;
  w.first[0] = -0.5 * v * v;
  w.first[1] = 1.5 * u2 - 2 * u;
  w.first[2] = -1.5 * u2 + u + 0.5;
  w.first[3] = 0.5 * u2;
  w.second[0] = v;
  w.second[1] = 3 * u - 2;
  w.second[2] = 1 - 3 * u;
  w.second[3] = u;
  return w;
}

DistanceField::DistanceField(int width, int height, double resolution_m, Vector2d origin_m,
                             const std::vector<std::uint8_t>& blocked)
    : width_(width), height_(height), resolution_m_(resolution_m), origin_m_(origin_m) {
  checkInputs(width, height, resolution_m, origin_m, blocked.size());
  constexpr int M = kMarginNodes;
  nodes_x_ = width + 1 + 2 * M;
  nodes_y_ = height + 1 + 2 * M;
  const std::size_t nx = nodes_x_, ny = nodes_y_;
  // Cells padded to (nx + 1) × (ny + 1), blocked outside the grid: padded cell (a, b) is grid
  // cell (a − M − 1, b − M − 1), so storage node (a, b) touches padded cells a..a+1 × b..b+1.
  const std::size_t px = nx + 1;
  std::vector<std::uint8_t> cell(px * (ny + 1), 1);
  std::size_t free_cells = 0;
  for (int cy = 0; cy < height; ++cy)
    for (int cx = 0; cx < width; ++cx) {
      const bool is_blocked = blocked[static_cast<std::size_t>(cy) * width + cx] != 0;
      cell[(cy + M + 1) * px + (cx + M + 1)] = is_blocked;
      free_cells += !is_blocked;
    }
  has_free_cell_ = free_cells > 0;
  // A node is on the blocked union when one of its 4 cells is blocked, on the free union when
  // one is free; on both, D = 0.
  std::vector<std::uint8_t> blocked_node(nx * ny), free_node(nx * ny);
  for (std::size_t b = 0; b < ny; ++b)
    for (std::size_t a = 0; a < nx; ++a) {
      const std::size_t c = b * px + a;
      const int count = cell[c] + cell[c + 1] + cell[c + px] + cell[c + px + 1];
      blocked_node[b * nx + a] = count > 0;
      free_node[b * nx + a] = count < 4;
    }
  // Outside the blocked union D = distance to the nearest blocked node; inside it, D = −distance
  // to the nearest free node (a node's nearest point of a lattice square is a corner of it).
  // One of the two squared distances is 0 at every node.
  node_m_ = squaredDistanceToSites(blocked_node, nodes_x_, nodes_y_);
  const std::vector<double> to_free = squaredDistanceToSites(free_node, nodes_x_, nodes_y_);
  double max_abs_m = 0;
  for (std::size_t k = 0; k < node_m_.size(); ++k) {
    node_m_[k] = resolution_m * (std::sqrt(node_m_[k]) - std::sqrt(to_free[k]));
    if (std::isfinite(node_m_[k])) max_abs_m = std::max(max_abs_m, std::abs(node_m_[k]));
  }
  // The bound (docs/distance_field.md §2): with weights w_k ≥ 0, Σ w_k = 1, Σ w_k n_k = p and D
  // 1-Lipschitz, |B(p) − D(p)| = |Σ w_k (D(n_k) − D(p))| ≤ Σ w_k |n_k − p| ≤ sqrt(Σ w_k |n_k − p|²)
  // (Jensen); the tensor weights split the second moment into x and y, each h²/3 for the cubic
  // B-spline at every shift, so the bound is h·sqrt(2/3). Added: an allowance for double rounding
  // (node values, weights, the 16-term sums and p's lattice coordinates), a few ulps of the
  // largest magnitudes involved, taken 256 ulps to be safe (≈ 1e-11 m on a 100 m map).
  const double magnitude_m = max_abs_m + origin_m.cwiseAbs().maxCoeff() +
                             resolution_m * static_cast<double>(nodes_x_ + nodes_y_);
  error_bound_m_ = resolution_m * std::sqrt(2.0 / 3.0) + 256 * DBL_EPSILON * magnitude_m;
}

double DistanceField::nodeDistance(int i, int j) const {
  constexpr int M = kMarginNodes;
  if (i < -M || i > width_ + M || j < -M || j > height_ + M)
    throw std::out_of_range("DistanceField::nodeDistance: node (" + std::to_string(i) + ", " +
                            std::to_string(j) + ") is outside the stored lattice");
  return node_m_[static_cast<std::size_t>(j + M) * nodes_x_ + (i + M)];
}

Vector2d DistanceField::splineMin() const {
  return origin_m_ - Vector2d::Constant(resolution_m_ * (kMarginNodes - 1));
}

Vector2d DistanceField::splineMax() const {
  return origin_m_ + resolution_m_ * Vector2d(double(width_ + kMarginNodes - 1),
                                              double(height_ + kMarginNodes - 1));
}

FieldValue DistanceField::splineValue(double tx, double ty) const {
  // t ≥ 1, so truncation is the floor; the last interval is closed (u = 1 on the far edge).
  const int ix = std::min(static_cast<int>(tx), nodes_x_ - 3);
  const int iy = std::min(static_cast<int>(ty), nodes_y_ - 3);
  const CubicBSplineWeights wx = cubicBSplineWeights(tx - ix);
  const CubicBSplineWeights wy = cubicBSplineWeights(ty - iy);
  const std::size_t stride = static_cast<std::size_t>(nodes_x_);
  const double* corner = node_m_.data() + static_cast<std::size_t>(iy - 1) * stride + (ix - 1);
  // Each of the 4 rows reduced along x (value, ∂u, ∂u²), then those along y: 72 multiply-adds.
  double r0[4], r1[4], r2[4];
  for (int b = 0; b < 4; ++b) {
    const double* c = corner + b * stride;
    r0[b] = wx.value[0] * c[0] + wx.value[1] * c[1] + wx.value[2] * c[2] + wx.value[3] * c[3];
    r1[b] = wx.first[0] * c[0] + wx.first[1] * c[1] + wx.first[2] * c[2] + wx.first[3] * c[3];
    r2[b] = wx.second[0] * c[0] + wx.second[1] * c[1] + wx.second[2] * c[2] + wx.second[3] * c[3];
  }
  double s00 = 0, s10 = 0, s01 = 0, s20 = 0, s02 = 0, s11 = 0;
  for (int b = 0; b < 4; ++b) {
    s00 += wy.value[b] * r0[b];
    s10 += wy.value[b] * r1[b];
    s20 += wy.value[b] * r2[b];
    s01 += wy.first[b] * r0[b];
    s11 += wy.first[b] * r1[b];
    s02 += wy.second[b] * r0[b];
  }
  const double per_m = 1 / resolution_m_;  // d/dp = (1/h) d/dt
  FieldValue out;
  out.value = s00 - error_bound_m_;
  out.gradient = Vector2d(s10, s01) * per_m;
  out.hessian << s20, s11, s11, s02;
  out.hessian *= per_m * per_m;
  return out;
}

FieldValue DistanceField::value(const Vector2d& p_m) const {
  FieldValue out;
  if (std::isnan(p_m.x()) || std::isnan(p_m.y())) {
    out.value = std::numeric_limits<double>::quiet_NaN();
    out.gradient.setConstant(out.value);
    out.hessian.setConstant(out.value);
    return out;
  }
  if (!has_free_cell_) {
    out.value = -kInf;  // D = −∞: no free point anywhere
    return out;
  }
  const Vector2d t = (p_m - origin_m_) / resolution_m_ + Vector2d::Constant(double(kMarginNodes));
  const Vector2d t_in =
      t.cwiseMax(Vector2d::Ones()).cwiseMin(Vector2d(double(nodes_x_ - 2), double(nodes_y_ - 2)));
  out = splineValue(t_in.x(), t_in.y());
  if (t_in == t) return out;
  // Beyond the spline's rectangle: S(p) = S(q) − |p − q| ≤ D(q) − |p − q| ≤ D(p), q = the
  // nearest point of the rectangle. With P the unclamped axes and u = (p − q)/r: ∇ = P∇S(q) − u,
  // ∇² = P ∇²S(q) P − (I − P − u uᵀ)/r. p − q in metres, so that r is accurate far away.
  Vector2d d_m = Vector2d::Zero();
  Matrix2d clamped = Matrix2d::Zero();
  for (int k = 0; k < 2; ++k) {
    if (t_in(k) == t(k)) continue;
    d_m(k) = p_m(k) - (origin_m_(k) + (t_in(k) - kMarginNodes) * resolution_m_);
    clamped(k, k) = 1;
  }
  const double r_m = d_m.norm();
  if (r_m == 0) return out;  // outside by a rounding of t only
  if (!std::isfinite(r_m)) {
    out = FieldValue();
    out.value = -kInf;
    return out;
  }
  const Vector2d u = d_m / r_m;
  for (int k = 0; k < 2; ++k) {
    if (clamped(k, k) == 0) continue;
    out.gradient(k) = 0;
    out.hessian.row(k).setZero();
    out.hessian.col(k).setZero();
  }
  out.gradient -= u;
  out.hessian -= (clamped - u * u.transpose()) / r_m;
  out.value -= r_m * (1 + 4 * DBL_EPSILON);  // r's own rounding, so that S ≤ D stays true
  return out;
}

}  // namespace omniplan
