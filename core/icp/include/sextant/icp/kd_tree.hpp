#pragma once
// Fixed-capacity kd-tree for nearest-neighbour and k-nearest queries in 2D or 3D.
//
// Memory: every array is sized at construction from max_points; build() and the queries never
// allocate. build() copies the points into tree order (leaves are contiguous runs, so a leaf
// scan reads sequential memory instead of chasing an index per point); returned indices refer
// to the span given to build(), which must stay valid until the next build() only for the
// hinted queries (the hint is checked against it). Splits are at the median of the widest
// dimension (std::nth_element), leaves hold at most leaf_size points.
//
// Pruning uses the squared distance from the query to the node's cell, updated incrementally
// one axis at a time (Arya & Mount 1993, "Algorithms for fast vector quantization", sec. 3;
// the same rule as nanoflann): a subtree is skipped when that lower bound already exceeds the
// current search radius, which prunes far more than the distance to the splitting plane alone.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <span>
#include <vector>

#include "sextant/icp/rigid_types.hpp"

namespace sextant::icp {

struct Neighbor {
  std::int32_t index = -1;                                     // into the built span; -1 = none
  double distance2 = std::numeric_limits<double>::infinity();  // squared distance [m^2]
};

template <int D>
class KdTree {
 public:
  // Largest k accepted by knn(): the result set lives on the stack.
  static constexpr std::size_t kMaxK = 32;

  KdTree(std::size_t max_points, std::size_t leaf_size)
      : leaf_size_(std::max<std::size_t>(1, leaf_size)) {
    index_.resize(max_points);
    sorted_.resize(max_points);
    // Leaves hold >= ceil(leaf/2) points once split, so leaves <= n / ceil(leaf/2) + 1 and a
    // binary tree has fewer than 2 * leaves nodes.
    const std::size_t min_leaf = std::max<std::size_t>(1, (leaf_size_ + 1) / 2);
    nodes_.reserve(2 * (max_points / min_leaf + 1) + 1);
  }

  [[nodiscard]] std::size_t capacity() const noexcept { return index_.size(); }
  [[nodiscard]] std::size_t size() const noexcept { return points_.size(); }

  // Indexes the points; false (tree left empty) if there are more than capacity() points.
  [[nodiscard]] bool build(std::span<const Vec<D>> points) {
    nodes_.clear();
    points_ = {};
    if (points.size() > index_.size()) return false;
    points_ = points;
    for (std::size_t i = 0; i < points.size(); ++i) index_[i] = static_cast<std::uint32_t>(i);
    if (!points.empty()) build_node(0, static_cast<std::uint32_t>(points.size()));
    for (std::size_t i = 0; i < points.size(); ++i) sorted_[i] = points[index_[i]];
    return true;
  }

  // Nearest point with squared distance < max_distance2, or index -1.
  [[nodiscard]] Neighbor nearest(const Vec<D>& q, double max_distance2) const {
    return nearest(q, max_distance2, -1);
  }

  // The same query seeded with a candidate (e.g. the previous ICP iteration's match of this
  // point, which has barely moved): its distance bounds the search from the start, so far
  // fewer nodes are visited. Still the exact nearest neighbour; hint -1 (or out of range) = none.
  [[nodiscard]] Neighbor nearest(const Vec<D>& q, double max_distance2, std::int32_t hint) const {
    std::array<Neighbor, 1> out{};
    const std::size_t n = knn(q, 1, max_distance2, out, hint, -1);
    return n == 1 ? out[0] : Neighbor{};
  }

  // Up to k (<= kMaxK, <= out.size()) nearest points sorted by distance; returns the count.
  std::size_t knn(const Vec<D>& q, std::size_t k, std::span<Neighbor> out) const {
    return knn(q, k, std::numeric_limits<double>::infinity(), out, -1, -1);
  }

  // Up to k nearest points with squared distance < max_distance2, sorted by distance; returns
  // the count. Hints (indices into the built span, -1 = none) are candidates scored first so
  // the radius shrinks from the start (e.g. last iteration's two nearest); the answer is the
  // exact k-nearest set either way.
  std::size_t knn(const Vec<D>& q, std::size_t k, double max_distance2, std::span<Neighbor> out,
                  std::int32_t hint_a, std::int32_t hint_b) const {
    k = std::min({k, kMaxK, out.size(), points_.size()});
    if (k == 0 || nodes_.empty()) return 0;
    KnnSet set{out.data(), k, 0, max_distance2, false};
    for (const std::int32_t h : {hint_a, hint_b}) {
      if (h < 0 || static_cast<std::size_t>(h) >= points_.size()) continue;
      set.insert(h, (points_[static_cast<std::size_t>(h)] - q).squaredNorm());
      set.hinted = true;
    }
    std::array<double, D> offsets{};  // per-axis offset of q from the current cell
    search(0, q, 0.0, offsets, set);
    return set.count;
  }

 private:
  struct Node {
    double split = 0.0;
    std::int32_t dim = -1;     // -1 = leaf
    std::uint32_t first = 0;   // leaf: begin into sorted_; inner: left child
    std::uint32_t second = 0;  // leaf: end into sorted_;   inner: right child
  };
  // Sorted result set bounded by a radius: worst() is the current search radius.
  struct KnnSet {
    Neighbor* items;
    std::size_t k;
    std::size_t count;
    double worst;  // current search radius^2: the k-th distance once k are held
    bool hinted;   // hints were inserted: the leaves may find them again
    void insert(std::int32_t idx, double d2) {
      if (!(d2 < worst)) return;
      if (hinted) {
        for (std::size_t i = 0; i < count; ++i) {
          if (items[i].index == idx) return;
        }
      }
      std::size_t pos = count < k ? count++ : k - 1;
      while (pos > 0 && items[pos - 1].distance2 > d2) {
        items[pos] = items[pos - 1];
        --pos;
      }
      items[pos] = Neighbor{idx, d2};
      if (count == k) worst = items[k - 1].distance2;
    }
  };

  std::uint32_t build_node(std::uint32_t begin, std::uint32_t end) {
    const auto id = static_cast<std::uint32_t>(nodes_.size());
    nodes_.emplace_back();
    if (end - begin <= leaf_size_) {
      nodes_[id].first = begin;
      nodes_[id].second = end;
      return id;
    }
    Vec<D> lo = points_[index_[begin]], hi = lo;
    for (std::uint32_t i = begin + 1; i < end; ++i) {
      lo = lo.cwiseMin(points_[index_[i]]);
      hi = hi.cwiseMax(points_[index_[i]]);
    }
    int dim = 0;
    (hi - lo).maxCoeff(&dim);
    const std::uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(
        index_.begin() + begin, index_.begin() + mid, index_.begin() + end,
        [&](std::uint32_t a, std::uint32_t b) { return points_[a][dim] < points_[b][dim]; });
    // Left holds coordinates <= split, right (from mid) holds coordinates >= split.
    nodes_[id].dim = dim;
    nodes_[id].split = points_[index_[mid]][dim];
    const std::uint32_t left = build_node(begin, mid);
    const std::uint32_t right = build_node(mid, end);
    nodes_[id].first = left;
    nodes_[id].second = right;
    return id;
  }

  // min_dist2 = squared distance from q to the cell of node id (sum of offsets[d]^2).
  void search(std::uint32_t id, const Vec<D>& q, double min_dist2, std::array<double, D>& offsets,
              KnnSet& set) const {
    const Node& n = nodes_[id];
    if (n.dim < 0) {
      for (std::uint32_t i = n.first; i < n.second; ++i) {
        const double d2 = (sorted_[i] - q).squaredNorm();
        if (d2 < set.worst) set.insert(static_cast<std::int32_t>(index_[i]), d2);
      }
      return;
    }
    const auto dim = static_cast<std::size_t>(n.dim);
    const double diff = q[n.dim] - n.split;
    search(diff < 0 ? n.first : n.second, q, min_dist2, offsets, set);
    // The far cell is at least |diff| away along dim; the other axes keep their offsets.
    const double saved = offsets[dim];
    const double far_dist2 = min_dist2 - saved * saved + diff * diff;
    if (far_dist2 < set.worst) {
      offsets[dim] = diff;
      search(diff < 0 ? n.second : n.first, q, far_dist2, offsets, set);
      offsets[dim] = saved;
    }
  }

  std::size_t leaf_size_;
  std::vector<std::uint32_t> index_;  // tree position -> index into points_
  std::vector<Vec<D>> sorted_;        // points_ in tree order
  std::vector<Node> nodes_;
  std::span<const Vec<D>> points_;
};

}  // namespace sextant::icp
