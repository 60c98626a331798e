// SST's nearest-neighbour query mix on our k-d forest (KdNearestNeighbors) and on nanoflann's
// dynamic index (KDTreeSingleIndexDynamicAdaptor, Debian's libnanoflann-dev), same states, same
// metric (StateMetric: |Δ(x, y)| + 0.5 |Δθ| on the circle + w |Δv|, w = 0.5 as the planner's
// default). Per SST iteration (ompl::control::SST::solve): nearestR(sample, selection radius) on
// the tree, nearest(sample) when that is empty, nearest(new state) on the witnesses, add the new
// state to the tree, and to the witnesses when it is farther than the pruning radius from all.
// Also counts the queries whose answers differ between the two (order included), and the answers
// holding two equal distances (a tie either structure may order its own way).
//
//   bench_nearest_neighbors [--iterations N] [--repetitions R]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

// nanoflann 1.4.3's dynamic index copies a bounding box that GCC 12 thinks may be uninitialised
// (in the library's init(), not here).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <nanoflann.hpp>
#pragma GCC diagnostic pop

#include "kinodynamic_ompl.hpp"  // StateMetric, StateGeometry (private header of the stage)
#include "ompl_kd_nearest_neighbors.hpp"
#include "timing.hpp"

using namespace omniplan;
using kinodynamic_ompl::StateGeometry;
using kinodynamic_ompl::StateMetric;

namespace {

constexpr double kSelectionRadius = 0.2;  // KinodynamicOptions defaults
constexpr double kPruningRadius = 0.1;

struct States {
  std::vector<PlanarState> keys;
  double velocity_weight = 0.5;
  std::size_t kdtree_get_point_count() const { return keys.size(); }
  double kdtree_get_pt(std::size_t index, std::size_t dim) const { return keys[index](dim); }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

// nanoflann's search adds per-coordinate terms to bound the distance to a cell from below. The
// metric is a sum of group norms, so |g_x|/√2 + |g_y|/√2 ≤ |(g_x, g_y)| and w Σ|g_vi|/√3 ≤ w|g_v|
// keep the bound valid (an exact search); θ contributes 0, since a cell's θ range may wrap.
struct StateMetricAdaptor {
  using ElementType = double;
  using DistanceType = double;
  const States& states;
  explicit StateMetricAdaptor(const States& s) : states(s) {}
  double evalMetric(const double* a, std::size_t b, std::size_t, double = -1) const {
    const Eigen::Map<const PlanarState> q(a);
    return StateMetric{states.velocity_weight}(q, states.keys[b]);
  }
  template <class U, class V>
  double accum_dist(U a, V b, std::size_t dim) const {
    const double gap = std::abs(a - b);
    if (dim < 2) return gap * std::sqrt(0.5);
    if (dim == 2) return 0.0;
    return states.velocity_weight * gap / std::sqrt(3.0);
  }
};

using Nanoflann =
    nanoflann::KDTreeSingleIndexDynamicAdaptor<StateMetricAdaptor, States, 6, std::size_t>;

// The same interface over both structures: indices into States::keys.
class NanoflannIndex {
 public:
  explicit NanoflannIndex(const States& states)
      : index_(6, states, nanoflann::KDTreeSingleIndexAdaptorParams(8)) {}
  void add(std::size_t i) {
    index_.addPoints(i, i);
    ++count_;
  }
  std::size_t nearest(const PlanarState& q) const {
    std::size_t index = 0;
    double distance = 0;
    nanoflann::KNNResultSet<double, std::size_t> result(1);
    result.init(&index, &distance);
    index_.findNeighbors(result, q.data(), nanoflann::SearchParams());
    return index;
  }
  void nearestR(const PlanarState& q, double radius, std::vector<std::size_t>& out) const {
    matches_.clear();
    nanoflann::RadiusResultSet<double, std::size_t> result(radius, matches_);
    index_.findNeighbors(result, q.data(), nanoflann::SearchParams());
    std::sort(matches_.begin(), matches_.end(), nanoflann::IndexDist_Sorter());
    out.clear();
    for (const auto& m : matches_) out.push_back(m.first);
  }
  std::size_t size() const { return count_; }

 private:
  Nanoflann index_;
  std::size_t count_ = 0;
  mutable std::vector<std::pair<std::size_t, double>> matches_;
};

// Queries are slot 0 of States::keys, which run() sets before each query.
class OursIndex {
 public:
  explicit OursIndex(const States& states)
      : index_([keys = &states.keys](const std::size_t& i) { return (*keys)[i]; },
               StateGeometry{StateMetric{states.velocity_weight}}) {}
  void add(std::size_t i) { index_.add(i); }
  std::size_t nearest(const PlanarState&) const { return index_.nearest(kQuery); }
  void nearestR(const PlanarState&, double radius, std::vector<std::size_t>& out) const {
    index_.nearestR(kQuery, radius, out);
  }
  std::size_t size() const { return index_.size(); }

 private:
  static constexpr std::size_t kQuery = 0;
  KdNearestNeighbors<std::size_t, PlanarState, StateGeometry> index_;
};

struct Answers {
  std::vector<std::vector<std::size_t>> near;  // nearestR answers
  std::vector<std::size_t> nearest;            // tree nearest (when nearestR was empty)
  std::vector<std::size_t> witness;            // witness nearest
};

// The pre-drawn random numbers of one run: samples and propagation steps.
struct Draws {
  std::vector<PlanarState> samples, steps;
};

Draws draw(int iterations) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  Draws d;
  for (int k = 0; k < iterations; ++k) {
    PlanarState s, step;
    s << 12 * u(rng), 8 * u(rng), kPi * (2 * u(rng) - 1), 2 * u(rng) - 1, 2 * u(rng) - 1,
        2 * u(rng) - 1;
    for (int c = 0; c < 6; ++c) step(c) = 0.15 * (2 * u(rng) - 1);
    d.samples.push_back(s);
    d.steps.push_back(step);
  }
  return d;
}

// One SST-like run; returns the answers. `states` grows with the tree (slot 0: the query).
template <class Index>
Answers run(const Draws& d, States& states, Answers* keep) {
  states.keys.assign(1, PlanarState::Zero());
  states.keys.reserve(2 * d.samples.size() + 2);
  Index tree(states), witnesses(states);
  PlanarState root;
  root << 1, 1, 0, 0, 0, 0;
  states.keys.push_back(root);
  tree.add(1);
  witnesses.add(1);
  Answers answers;
  std::vector<std::size_t> near;
  for (std::size_t k = 0; k < d.samples.size(); ++k) {
    const PlanarState& sample = d.samples[k];
    states.keys[0] = sample;
    tree.nearestR(sample, kSelectionRadius, near);
    std::size_t selected;
    if (near.empty()) {
      selected = tree.nearest(sample);
      if (keep) answers.nearest.push_back(selected);
    } else {
      selected = near.front();
    }
    if (keep) answers.near.push_back(near);
    PlanarState next = states.keys[selected] + d.steps[k];
    next(2) = wrapAngle(next(2));
    states.keys[0] = next;
    const std::size_t witness = witnesses.nearest(next);
    if (keep) answers.witness.push_back(witness);
    states.keys.push_back(next);
    const std::size_t id = states.keys.size() - 1;
    tree.add(id);
    if (StateMetric{states.velocity_weight}(next, states.keys[witness]) > kPruningRadius)
      witnesses.add(id);
  }
  return answers;
}

}  // namespace

int main(int argc, char** argv) {
  int iterations = 20000, repetitions = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--iterations" && i + 1 < argc)
      iterations = std::stoi(argv[++i]);
    else if (a == "--repetitions" && i + 1 < argc)
      repetitions = std::stoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: bench_nearest_neighbors [--iterations N] [--repetitions R]\n");
      return 2;
    }
  }
  const Draws d = draw(iterations);
  States states;
  Answers ours_answers, flann_answers;
  ours_answers = run<OursIndex>(d, states, &ours_answers);
  const std::size_t tree_size = states.keys.size() - 1;
  flann_answers = run<NanoflannIndex>(d, states, &flann_answers);

  // Same answers? And how many answers hold an exact distance tie?
  long differ = 0, ties = 0;
  const StateMetric metric{states.velocity_weight};
  for (std::size_t k = 0; k < ours_answers.near.size(); ++k) {
    if (ours_answers.near[k] != flann_answers.near[k]) ++differ;
    const auto& a = ours_answers.near[k];
    for (std::size_t j = 1; j < a.size(); ++j)
      if (metric(d.samples[k], states.keys[a[j]]) == metric(d.samples[k], states.keys[a[j - 1]]))
        ++ties;
  }
  differ += ours_answers.nearest != flann_answers.nearest;
  differ += ours_answers.witness != flann_answers.witness;
  std::printf("bench_nearest_neighbors: %d SST iterations, %zu states in the tree\n", iterations,
              tree_size);
  timing::printValue("queries with different answers", static_cast<double>(differ), "");
  timing::printValue("answers holding a distance tie (ours)", static_cast<double>(ties), "");

  const timing::Summary ours =
      timing::measureEach([&] { run<OursIndex>(d, states, nullptr); }, repetitions);
  const timing::Summary flann =
      timing::measureEach([&] { run<NanoflannIndex>(d, states, nullptr); }, repetitions);
  const double scale = 1e6 / iterations;  // µs per SST iteration
  timing::printFigure("KdNearestNeighbors, per SST iteration", ours, scale, "us");
  timing::printFigure("nanoflann dynamic, per SST iteration", flann, scale, "us");
  return 0;
}
