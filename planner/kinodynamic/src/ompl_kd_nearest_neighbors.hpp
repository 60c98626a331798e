#pragma once
// Exact nearest-neighbour queries for OMPL planners, on fixed-size keys (coordinate vectors)
// stored next to the elements: a forest of k-d trees kept by the logarithmic method (a buffer of
// `kBase` recent insertions, and trees of kBase·2^i entries merged like a binary counter), with
// removal by tombstones and a full rebuild when the dead outnumber the living.
//
// Why: OMPL's default (GNAT) spent ~1000 virtual metric calls, most of them cache misses, per
// SST query on the kinodynamic trees; here a query reads contiguous keys and prunes whole boxes.
//
// `Geometry` provides, for keys a, b and a box [lo, hi] (per coordinate):
//   double distance(const Key& a, const Key& b) const;            // the planner's metric
//   double lowerBound(const Key& q, const Key& lo, const Key& hi) const;  // ≤ distance(q, x) ∀x in
//   box double splitScale(int coordinate) const;                      // weight of a coordinate's
//   spread
// Results are sorted by distance, and identical for identical call sequences (deterministic).
#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <unordered_map>
#include <utility>
#include <vector>

#include <ompl/datastructures/NearestNeighbors.h>

namespace omniplan {

template <typename T, typename Key, typename Geometry>
class KdNearestNeighbors : public ompl::NearestNeighbors<T> {
 public:
  using Locate = std::function<Key(const T&)>;
  static constexpr std::size_t kBase = 64;     // buffer size, and size of the smallest tree
  static constexpr std::size_t kLeafSize = 8;  // entries per leaf

  KdNearestNeighbors(Locate locate, Geometry geometry)
      : locate_(std::move(locate)), geometry_(std::move(geometry)) {}

  bool reportsSortedResults() const override { return true; }

  void clear() override {
    buffer_.clear();
    trees_.clear();
    alive_.clear();
    ids_.clear();
    live_ = 0;
  }

  void add(const T& data) override {
    const auto id = static_cast<std::uint32_t>(alive_.size());
    alive_.push_back(1);
    ids_[data] = id;
    buffer_.push_back({locate_(data), data, id});
    ++live_;
    if (buffer_.size() >= kBase) flushBuffer();
  }

  bool remove(const T& data) override {
    const auto it = ids_.find(data);
    if (it == ids_.end()) return false;
    alive_[it->second] = 0;
    ids_.erase(it);
    --live_;
    if (alive_.size() > 4 * kBase && alive_.size() - live_ > 2 * live_ + kBase) rebuildAll();
    return true;
  }

  T nearest(const T& data) const override {
    std::vector<T> one;
    nearestK(data, 1, one);
    if (one.empty()) throw std::runtime_error("KdNearestNeighbors: no elements");
    return one.front();
  }

  void nearestK(const T& data, std::size_t k, std::vector<T>& nbh) const override {
    nbh.clear();
    if (k == 0 || live_ == 0) return;
    const Key q = locate_(data);
    best_.clear();
    for (const Entry& e : buffer_)
      if (alive_[e.id]) consider(e, geometry_.distance(q, e.key), k);
    for (const Tree& tree : trees_)
      if (!tree.nodes.empty()) searchK(tree, 0, q, k);
    for (const auto& b : best_) nbh.push_back(b.second);
  }

  void nearestR(const T& data, double radius, std::vector<T>& nbh) const override {
    nbh.clear();
    if (live_ == 0) return;
    const Key q = locate_(data);
    best_.clear();
    for (const Entry& e : buffer_) {
      if (!alive_[e.id]) continue;
      const double d = geometry_.distance(q, e.key);
      if (d <= radius) best_.emplace_back(d, e.data);
    }
    for (const Tree& tree : trees_)
      if (!tree.nodes.empty()) searchR(tree, 0, q, radius);
    std::stable_sort(best_.begin(), best_.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& b : best_) nbh.push_back(b.second);
  }

  std::size_t size() const override { return live_; }

  void list(std::vector<T>& data) const override {
    data.clear();
    data.reserve(live_);
    for (const Tree& tree : trees_)
      for (const Entry& e : tree.entries)
        if (alive_[e.id]) data.push_back(e.data);
    for (const Entry& e : buffer_)
      if (alive_[e.id]) data.push_back(e.data);
  }

 private:
  struct Entry {
    Key key;
    T data;
    std::uint32_t id;
  };
  struct Node {
    Key lo, hi;  // bounding box of the node's entries
    std::uint32_t begin, end;
    std::int32_t left = -1, right = -1;
  };
  struct Tree {
    std::vector<Entry> entries;
    std::vector<Node> nodes;  // nodes[0] is the root
  };

  // Binary-counter merge: the buffer and every full tree below the first empty slot become one.
  void flushBuffer() {
    std::vector<Entry> merged;
    merged.swap(buffer_);
    std::size_t slot = 0;
    for (; slot < trees_.size() && !trees_[slot].entries.empty(); ++slot) {
      merged.insert(merged.end(), trees_[slot].entries.begin(), trees_[slot].entries.end());
      trees_[slot] = Tree{};
    }
    if (slot == trees_.size()) trees_.emplace_back();
    keepAlive(merged);
    build(trees_[slot], std::move(merged));
  }

  void rebuildAll() {
    std::vector<Entry> all;
    all.swap(buffer_);
    for (Tree& tree : trees_) all.insert(all.end(), tree.entries.begin(), tree.entries.end());
    keepAlive(all);
    // Fresh ids, so that the tombstone array does not grow without bound.
    std::vector<char>(all.size(), 1).swap(alive_);
    for (std::size_t i = 0; i < all.size(); ++i) {
      all[i].id = static_cast<std::uint32_t>(i);
      ids_[all[i].data] = all[i].id;
    }
    trees_.clear();
    std::size_t slot = 0;
    while ((kBase << slot) < all.size()) ++slot;
    trees_.resize(slot + 1);
    build(trees_[slot], std::move(all));
  }

  void keepAlive(std::vector<Entry>& entries) const {
    entries.erase(std::remove_if(entries.begin(), entries.end(),
                                 [this](const Entry& e) { return !alive_[e.id]; }),
                  entries.end());
  }

  void build(Tree& tree, std::vector<Entry> entries) {
    tree.entries = std::move(entries);
    tree.nodes.clear();
    if (tree.entries.empty()) return;
    tree.nodes.reserve(2 * tree.entries.size() / kLeafSize + 2);
    buildNode(tree, 0, static_cast<std::uint32_t>(tree.entries.size()));
  }

  std::int32_t buildNode(Tree& tree, std::uint32_t begin, std::uint32_t end) {
    const auto index = static_cast<std::int32_t>(tree.nodes.size());
    tree.nodes.emplace_back();
    Key lo = tree.entries[begin].key, hi = lo;
    for (std::uint32_t i = begin + 1; i < end; ++i) {
      lo = lo.cwiseMin(tree.entries[i].key);
      hi = hi.cwiseMax(tree.entries[i].key);
    }
    {
      Node& node = tree.nodes[index];
      node.lo = lo;
      node.hi = hi;
      node.begin = begin;
      node.end = end;
    }
    if (end - begin <= kLeafSize) return index;
    int axis = 0;
    double widest = -1;
    for (int c = 0; c < static_cast<int>(lo.size()); ++c) {
      const double spread = (hi(c) - lo(c)) * geometry_.splitScale(c);
      if (spread > widest) {
        widest = spread;
        axis = c;
      }
    }
    if (!(widest > 0)) return index;  // all keys equal: a (large) leaf
    const std::uint32_t middle = begin + (end - begin) / 2;
    std::nth_element(tree.entries.begin() + begin, tree.entries.begin() + middle,
                     tree.entries.begin() + end, [axis](const Entry& a, const Entry& b) {
                       if (a.key(axis) != b.key(axis)) return a.key(axis) < b.key(axis);
                       return a.id < b.id;  // a strict total order: deterministic
                     });
    const std::int32_t left = buildNode(tree, begin, middle);
    const std::int32_t right = buildNode(tree, middle, end);
    tree.nodes[index].left = left;
    tree.nodes[index].right = right;
    return index;
  }

  void searchK(const Tree& tree, std::int32_t index, const Key& q, std::size_t k) const {
    const Node& node = tree.nodes[index];
    if (node.left < 0) {
      for (std::uint32_t i = node.begin; i < node.end; ++i) {
        const Entry& e = tree.entries[i];
        if (alive_[e.id]) consider(e, geometry_.distance(q, e.key), k);
      }
      return;
    }
    const Node& a = tree.nodes[node.left];
    const Node& b = tree.nodes[node.right];
    const double da = geometry_.lowerBound(q, a.lo, a.hi);
    const double db = geometry_.lowerBound(q, b.lo, b.hi);
    const bool left_first = da <= db;
    const double d_first = left_first ? da : db, d_second = left_first ? db : da;
    if (!full(k) || d_first < best_.back().first)
      searchK(tree, left_first ? node.left : node.right, q, k);
    if (!full(k) || d_second < best_.back().first)
      searchK(tree, left_first ? node.right : node.left, q, k);
  }

  void searchR(const Tree& tree, std::int32_t index, const Key& q, double radius) const {
    const Node& node = tree.nodes[index];
    if (geometry_.lowerBound(q, node.lo, node.hi) > radius) return;
    if (node.left < 0) {
      for (std::uint32_t i = node.begin; i < node.end; ++i) {
        const Entry& e = tree.entries[i];
        if (!alive_[e.id]) continue;
        const double d = geometry_.distance(q, e.key);
        if (d <= radius) best_.emplace_back(d, e.data);
      }
      return;
    }
    searchR(tree, node.left, q, radius);
    searchR(tree, node.right, q, radius);
  }

  bool full(std::size_t k) const { return best_.size() >= k; }

  // Keeps the k best, sorted ascending; equal distances in visiting order.
  void consider(const Entry& e, double d, std::size_t k) const {
    if (full(k) && !(d < best_.back().first)) return;
    auto it = std::upper_bound(best_.begin(), best_.end(), d,
                               [](double value, const auto& b) { return value < b.first; });
    best_.insert(it, {d, e.data});
    if (best_.size() > k) best_.pop_back();
  }

  Locate locate_;
  Geometry geometry_;
  std::vector<Entry> buffer_;
  std::vector<Tree> trees_;  // trees_[i]: empty or ≤ kBase·2^i entries
  std::vector<char> alive_;  // by id
  std::unordered_map<T, std::uint32_t> ids_;
  std::size_t live_ = 0;
  mutable std::vector<std::pair<double, T>> best_;  // query scratch
};

}  // namespace omniplan
