// Ipopt's multipliers to and from MeshDuals: per point and per unit of quadrature weight, keyed
// by what each row or bound is, so a warm start can carry them to another mesh.
#include <algorithm>
#include <cmath>

#include "collocation_problem_impl.hpp"
#include "mesh.hpp"

namespace omniplan {

namespace {

// Keys of a point's multipliers (MeshDuals::Entry::key).
constexpr int kLowerBoundKey = 0;   // + variable 0 … 8
constexpr int kUpperBoundKey = 10;  // + variable
constexpr int kWheelRowKey = 100;   // + reaction, no-slip and robust row
constexpr int kTaskRowKey = 400;    // + task row
constexpr int kCircleKey = 1000;    // + circle
constexpr int kHullKey = 1000000;   // + 1000 hull + vertex

// Simpson weight of each point of a mesh (normalised time).
std::vector<double> quadratureWeights(const std::vector<double>& fractions) {
  const int K = static_cast<int>(fractions.size());
  std::vector<double> w(2 * K + 1, 0.0);
  for (int k = 0; k < K; ++k) {
    w[2 * k] += fractions[k] / 6;
    w[2 * k + 1] = 4 * fractions[k] / 6;
    w[2 * k + 2] += fractions[k] / 6;
  }
  return w;
}

// Density of `key` at normalised time s: at a point of the old mesh that has it, its own; else
// the linear blend of the nearest old points before and after s that have it (or the one side
// that does). A midpoint has no voltage bounds, so a knot made of one takes its knots'.
class DensityLookup {
 public:
  explicit DensityLookup(const MeshDuals& duals) : duals_(duals) {}

  void moveTo(double s) {
    const std::vector<double>& t = duals_.point_times;
    s_ = s;
    const auto after = std::upper_bound(t.begin(), t.end(), s);
    before_ = std::clamp(static_cast<int>(after - t.begin()) - 1, 0, last());
    exact_ = -1;
    if (std::abs(t[before_] - s) <= 1e-12) exact_ = before_;
    if (before_ + 1 <= last() && std::abs(t[before_ + 1] - s) <= 1e-12) exact_ = before_ + 1;
  }

  double operator()(int key) const {
    if (exact_ >= 0)
      if (const double* own = find(exact_, key)) return *own;
    constexpr int kReach = 2;  // points either side
    int a = -1, b = -1;
    for (int j = before_; j >= std::max(0, before_ - kReach) && a < 0; --j)
      if (j != exact_ && find(j, key)) a = j;
    for (int j = before_ + 1; j <= std::min(last(), before_ + 1 + kReach) && b < 0; ++j)
      if (j != exact_ && find(j, key)) b = j;
    if (a >= 0 && b >= 0) {
      const std::vector<double>& t = duals_.point_times;
      const double blend = std::clamp((s_ - t[a]) / (t[b] - t[a]), 0.0, 1.0);
      return (1 - blend) * *find(a, key) + blend * *find(b, key);
    }
    if (a >= 0) return *find(a, key);
    if (b >= 0) return *find(b, key);
    return 0;
  }

 private:
  int last() const { return static_cast<int>(duals_.point_times.size()) - 1; }
  const double* find(int p, int key) const {
    const std::vector<MeshDuals::Entry>& entries = duals_.points[p];
    const auto it = std::lower_bound(entries.begin(), entries.end(), key,
                                     [](const MeshDuals::Entry& e, int k) { return e.key < k; });
    return it != entries.end() && it->key == key ? &it->density : nullptr;
  }

  const MeshDuals& duals_;
  double s_ = 0;
  int before_ = 0, exact_ = -1;
};

// Calls visit(row, key) for every path row of point p, in row order.
template <class Visit>
void forEachPathRow(const CollocationTranscription::Impl& d, int p, Visit visit) {
  int row = d.pathRowStart(p);
  const int fixed = d.reaction_rows + d.friction_rows + d.robust_rows;
  for (int r = 0; r < fixed; ++r) visit(row++, kWheelRowKey + r);
  if (p > 0) {
    for (int c : d.point_circles[p]) visit(row++, kCircleKey + c);
    for (int q : d.point_hulls[p])
      for (int v = 0; v < static_cast<int>(d.hulls[q].size()); ++v)
        visit(row++, kHullKey + 1000 * q + v);
  }
  for (int r = 0; row < d.pathRowStart(p + 1); ++r) visit(row++, kTaskRowKey + r);
}

int pointVariables(int p) {
  return p % 2 ? 6 : kPointSize;
}

}  // namespace

MeshDuals CollocationTranscription::meshDuals(const CollocationDuals& duals,
                                              const std::vector<double>& fractions) const {
  const Impl& d = *impl_;
  MeshDuals out;
  out.point_times = pointTimes(fractions);
  const std::vector<double> w = quadratureWeights(fractions);
  out.points.resize(d.P);
  for (int p = 0; p < d.P; ++p) {
    std::vector<MeshDuals::Entry>& entries = out.points[p];
    const int base = d.pointIndex(p);
    for (int j = 0; j < pointVariables(p); ++j) {
      entries.push_back({kLowerBoundKey + j, duals.lower[base + j] / w[p]});
      entries.push_back({kUpperBoundKey + j, duals.upper[base + j] / w[p]});
    }
    forEachPathRow(d, p, [&](int row, int key) {
      entries.push_back({key, duals.constraints[row] / w[p]});
    });
    std::sort(entries.begin(), entries.end(),
              [](const MeshDuals::Entry& a, const MeshDuals::Entry& b) { return a.key < b.key; });
  }
  out.intervals.resize(d.K);
  out.interval_times.resize(d.K);
  for (int k = 0; k < d.K; ++k) {
    out.interval_times[k] = out.point_times[2 * k + 1];
    for (int r = 0; r < 12; ++r)
      out.intervals[k][r] =
          duals.constraints[d.interval_rows * k + r] / (r < 6 ? 1.0 : fractions[k]);
  }
  out.global_rows.assign(duals.constraints.begin() + d.goal_row, duals.constraints.end());
  for (int s = 0; s < d.S; ++s) {
    out.duration_lower.push_back(duals.lower[d.segmentDurationIndex(s)]);
    out.duration_upper.push_back(duals.upper[d.segmentDurationIndex(s)]);
  }
  return out;
}

CollocationDuals CollocationTranscription::packDuals(const MeshDuals& from) const {
  const Impl& d = *impl_;
  CollocationDuals out;
  out.lower.assign(d.n, 0.0);
  out.upper.assign(d.n, 0.0);
  out.constraints.assign(d.m, 0.0);
  if (from.empty()) return out;
  const std::vector<double> s = pointTimes(d.setup.interval_fractions);
  const std::vector<double> w = quadratureWeights(d.setup.interval_fractions);
  DensityLookup density(from);
  for (int p = 0; p < d.P; ++p) {
    density.moveTo(s[p]);
    const int base = d.pointIndex(p);
    for (int j = 0; j < pointVariables(p); ++j) {
      out.lower[base + j] = density(kLowerBoundKey + j) * w[p];
      out.upper[base + j] = density(kUpperBoundKey + j) * w[p];
    }
    forEachPathRow(d, p, [&](int row, int key) { out.constraints[row] = density(key) * w[p]; });
  }
  // An interval takes the multipliers of the old interval its midpoint lies in.
  const int old_K = static_cast<int>(from.intervals.size());
  for (int k = 0; k < d.K; ++k) {
    const double mid = s[2 * k + 1];
    int j = 0;
    while (j + 1 < old_K && from.point_times[2 * j + 2] <= mid) ++j;
    const double tau = d.setup.interval_fractions[k];
    for (int r = 0; r < 12; ++r)
      out.constraints[d.interval_rows * k + r] = from.intervals[j][r] * (r < 6 ? 1.0 : tau);
  }
  if (static_cast<int>(from.global_rows.size()) == d.m - d.goal_row)
    std::copy(from.global_rows.begin(), from.global_rows.end(),
              out.constraints.begin() + d.goal_row);
  if (static_cast<int>(from.duration_lower.size()) == d.S)
    for (int k = 0; k < d.S; ++k) {
      out.lower[d.segmentDurationIndex(k)] = from.duration_lower[k];
      out.upper[d.segmentDurationIndex(k)] = from.duration_upper[k];
    }
  return out;
}

}  // namespace omniplan
