#pragma once
// Fixed-capacity voxel map of world points (KISS-ICP's VoxelHashMap without reallocation):
// voxel blocks live in a pool sized from max_voxels, each holding up to points_per_voxel
// points; an open-addressing hash index (linear probing, 2x the pool) maps voxel keys to
// blocks. Removing far voxels returns their blocks to the free list and rebuilds the index.
// No allocation after construction.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "sextant/icp/rigid_types.hpp"

namespace sextant::lidar_odometry {

template <int D>
class VoxelMap {
 public:
  using Vec = sextant::icp::Vec<D>;
  using Key = Eigen::Matrix<std::int64_t, D, 1>;

  VoxelMap(double voxel_size, std::size_t max_voxels, std::size_t points_per_voxel)
      : inv_voxel_(1.0 / voxel_size),
        per_voxel_(points_per_voxel),
        keys_(max_voxels),
        counts_(max_voxels, 0),
        points_(max_voxels * points_per_voxel),
        free_(max_voxels),
        live_(max_voxels) {
    std::size_t cap = 1;
    while (cap < 2 * max_voxels) cap <<= 1;
    index_.assign(cap, kEmpty);
    clear();
  }

  void clear() {
    for (std::size_t i = 0; i < free_.size(); ++i)
      free_[i] = static_cast<std::uint32_t>(free_.size() - 1 - i);
    n_free_ = free_.size();
    n_live_ = 0;
    std::fill(index_.begin(), index_.end(), kEmpty);
  }

  [[nodiscard]] bool empty() const noexcept { return n_live_ == 0; }
  [[nodiscard]] std::size_t voxel_count() const noexcept { return n_live_; }
  // Points that found no free voxel block since construction.
  [[nodiscard]] std::size_t refused_points() const noexcept { return refused_; }

  // Adds world points; a full voxel ignores further points (KISS-ICP rule).
  void add(std::span<const Vec> world_points) {
    for (const Vec& p : world_points) {
      const Key k = key_of(p);
      std::size_t slot = find_slot(k);
      std::uint32_t block = index_[slot];
      if (block == kEmpty) {
        if (n_free_ == 0) {
          ++refused_;
          continue;
        }
        block = free_[--n_free_];
        keys_[block] = k;
        counts_[block] = 0;
        index_[slot] = block;
        live_[n_live_++] = block;
      }
      if (counts_[block] < per_voxel_) points_[block * per_voxel_ + counts_[block]++] = p;
    }
  }

  // Drops voxels whose first point is farther than radius from origin (KISS-ICP rule).
  void remove_far(const Vec& origin, double radius) {
    const double r2 = radius * radius;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n_live_; ++i) {
      const std::uint32_t b = live_[i];
      if ((points_[b * per_voxel_] - origin).squaredNorm() > r2) {
        free_[n_free_++] = b;
      } else {
        live_[kept++] = b;
      }
    }
    if (kept == n_live_) return;
    n_live_ = kept;
    std::fill(index_.begin(), index_.end(), kEmpty);
    for (std::size_t i = 0; i < n_live_; ++i) index_[find_slot(keys_[live_[i]])] = live_[i];
  }

  // Copies every stored point into out (capacity max_voxels * points_per_voxel); returns count.
  std::size_t gather(std::span<Vec> out) const {
    std::size_t n = 0;
    for (std::size_t i = 0; i < n_live_; ++i) {
      const std::uint32_t b = live_[i];
      for (std::size_t j = 0; j < counts_[b] && n < out.size(); ++j)
        out[n++] = points_[b * per_voxel_ + j];
    }
    return n;
  }

  [[nodiscard]] std::size_t point_capacity() const noexcept { return points_.size(); }

 private:
  static constexpr std::uint32_t kEmpty = 0xffffffffu;

  [[nodiscard]] Key key_of(const Vec& p) const {
    return (p * inv_voxel_).array().floor().template cast<std::int64_t>().matrix();
  }
  [[nodiscard]] std::size_t find_slot(const Key& k) const {
    // Hash of Teschner et al. 2003 (the one KISS-ICP and OpenVDB-style maps use).
    constexpr std::uint64_t primes[3] = {73856093u, 19349669u, 83492791u};
    std::uint64_t h = 0;
    for (int d = 0; d < D; ++d) h ^= static_cast<std::uint64_t>(k[d]) * primes[d];
    const std::size_t mask = index_.size() - 1;
    std::size_t slot = static_cast<std::size_t>(h) & mask;
    while (index_[slot] != kEmpty && keys_[index_[slot]] != k) slot = (slot + 1) & mask;
    return slot;
  }

  double inv_voxel_;
  std::size_t per_voxel_;
  std::vector<Key> keys_;
  std::vector<std::size_t> counts_;
  std::vector<Vec> points_;
  std::vector<std::uint32_t> free_;
  std::vector<std::uint32_t> live_;
  std::vector<std::uint32_t> index_;
  std::size_t n_free_ = 0;
  std::size_t n_live_ = 0;
  std::size_t refused_ = 0;
};

}  // namespace sextant::lidar_odometry
