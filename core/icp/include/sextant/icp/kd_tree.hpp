#pragma once
// Fixed-capacity kd-tree for nearest-neighbour and k-nearest queries in 2D or 3D.
//
// Memory: every array is sized at construction from max_points; build() and the queries never
// allocate. The tree indexes a caller-owned span of points (not copied): the span must stay
// valid and unchanged until the next build(). Splits are at the median of the widest
// dimension (std::nth_element), leaves hold at most leaf_size points.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "sextant/icp/rigid_types.hpp"

namespace sextant::icp {

struct Neighbor {
  std::int32_t index = -1;                                  // into the built span; -1 = none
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
    return true;
  }

  // Nearest point with squared distance < max_distance2, or index -1.
  [[nodiscard]] Neighbor nearest(const Vec<D>& q, double max_distance2) const {
    Neighbor best{-1, max_distance2};
    if (!nodes_.empty()) search_nearest(0, q, best);
    if (best.index < 0) best.distance2 = std::numeric_limits<double>::infinity();
    return best;
  }

  // The same query seeded with a candidate (e.g. the previous ICP iteration's match of this
  // point, which has barely moved): its distance bounds the search from the start, so far
  // fewer nodes are visited. Still the exact nearest neighbour; hint -1 (or out of range) = none.
  [[nodiscard]] Neighbor nearest(const Vec<D>& q, double max_distance2, std::int32_t hint) const {
    Neighbor best{-1, max_distance2};
    if (hint >= 0 && static_cast<std::size_t>(hint) < points_.size()) {
      const double d2 = (points_[static_cast<std::size_t>(hint)] - q).squaredNorm();
      if (d2 < max_distance2) best = Neighbor{hint, d2};
    }
    if (!nodes_.empty()) search_nearest(0, q, best);
    if (best.index < 0) best.distance2 = std::numeric_limits<double>::infinity();
    return best;
  }

  // Up to k (<= kMaxK, <= out.size()) nearest points sorted by distance; returns the count.
  std::size_t knn(const Vec<D>& q, std::size_t k, std::span<Neighbor> out) const {
    k = std::min({k, kMaxK, out.size(), points_.size()});
    if (k == 0 || nodes_.empty()) return 0;
    KnnSet set{out.data(), k, 0};
    search_knn(0, q, set);
    return set.count;
  }

 private:
  struct Node {
    double split = 0.0;
    std::int32_t dim = -1;  // -1 = leaf
    std::uint32_t begin = 0, end = 0;  // leaf range into index_
    std::uint32_t left = 0, right = 0;
  };
  struct KnnSet {
    Neighbor* items;
    std::size_t k;
    std::size_t count;
    [[nodiscard]] double worst() const {
      return count < k ? std::numeric_limits<double>::infinity() : items[count - 1].distance2;
    }
    void insert(std::int32_t idx, double d2) {
      if (d2 >= worst()) return;
      std::size_t pos = count < k ? count++ : k - 1;
      while (pos > 0 && items[pos - 1].distance2 > d2) {
        items[pos] = items[pos - 1];
        --pos;
      }
      items[pos] = Neighbor{idx, d2};
    }
  };

  std::uint32_t build_node(std::uint32_t begin, std::uint32_t end) {
    const auto id = static_cast<std::uint32_t>(nodes_.size());
    nodes_.emplace_back();
    if (end - begin <= leaf_size_) {
      nodes_[id].begin = begin;
      nodes_[id].end = end;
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
    std::nth_element(index_.begin() + begin, index_.begin() + mid, index_.begin() + end,
                     [&](std::uint32_t a, std::uint32_t b) { return points_[a][dim] < points_[b][dim]; });
    // Left holds coordinates <= split, right (from mid) holds coordinates >= split.
    nodes_[id].dim = dim;
    nodes_[id].split = points_[index_[mid]][dim];
    const std::uint32_t left = build_node(begin, mid);
    const std::uint32_t right = build_node(mid, end);
    nodes_[id].left = left;
    nodes_[id].right = right;
    return id;
  }

  void search_nearest(std::uint32_t id, const Vec<D>& q, Neighbor& best) const {
    const Node& n = nodes_[id];
    if (n.dim < 0) {
      for (std::uint32_t i = n.begin; i < n.end; ++i) {
        const double d2 = (points_[index_[i]] - q).squaredNorm();
        if (d2 < best.distance2) best = Neighbor{static_cast<std::int32_t>(index_[i]), d2};
      }
      return;
    }
    const double diff = q[n.dim] - n.split;
    search_nearest(diff < 0 ? n.left : n.right, q, best);
    if (diff * diff < best.distance2) search_nearest(diff < 0 ? n.right : n.left, q, best);
  }

  void search_knn(std::uint32_t id, const Vec<D>& q, KnnSet& set) const {
    const Node& n = nodes_[id];
    if (n.dim < 0) {
      for (std::uint32_t i = n.begin; i < n.end; ++i)
        set.insert(static_cast<std::int32_t>(index_[i]), (points_[index_[i]] - q).squaredNorm());
      return;
    }
    const double diff = q[n.dim] - n.split;
    search_knn(diff < 0 ? n.left : n.right, q, set);
    if (diff * diff < set.worst()) search_knn(diff < 0 ? n.right : n.left, q, set);
  }

  std::size_t leaf_size_;
  std::vector<std::uint32_t> index_;
  std::vector<Node> nodes_;
  std::span<const Vec<D>> points_;
};

}  // namespace sextant::icp
