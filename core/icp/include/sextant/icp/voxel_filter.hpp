#pragma once
// Voxel-grid downsampling: every occupied cubic voxel of edge voxel_size is replaced by the
// centroid of its points (the same rule as PCL's VoxelGrid, so benchmarks compare like with
// like). Output order is the lexicographic order of the voxel keys: deterministic.
//
// Memory: key and order buffers are sized at construction from max_points; apply() never
// allocates (std::sort is in-place). Inputs must be finite with |coordinate| / voxel_size
// well inside int64 range (the registration filters points beyond max_abs_coordinate first).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "sextant/icp/rigid_types.hpp"

namespace sextant::icp {

template <int D>
class VoxelFilter {
 public:
  using Key = Eigen::Matrix<std::int64_t, D, 1>;

  explicit VoxelFilter(std::size_t max_points) : keys_(max_points), order_(max_points) {}

  [[nodiscard]] std::size_t capacity() const noexcept { return keys_.size(); }

  // Writes the voxel centroids of in[] into out[0..returned). in.size() must be <= capacity()
  // and out.size() >= in.size() (there are never more voxels than points); otherwise returns 0.
  // voxel_size <= 0 copies the input. in and out may not overlap.
  std::size_t apply(std::span<const Vec<D>> in, double voxel_size, std::span<Vec<D>> out) {
    if (in.size() > keys_.size() || out.size() < in.size()) return 0;
    if (voxel_size <= 0.0) {
      std::copy(in.begin(), in.end(), out.begin());
      return in.size();
    }
    const double inv = 1.0 / voxel_size;
    Key lo = Key::Constant(std::numeric_limits<std::int64_t>::max());
    Key hi = Key::Constant(std::numeric_limits<std::int64_t>::min());
    for (std::size_t i = 0; i < in.size(); ++i) {
      keys_[i] = (in[i] * inv).array().floor().template cast<std::int64_t>().matrix();
      lo = lo.cwiseMin(keys_[i]);
      hi = hi.cwiseMax(keys_[i]);
    }
    // Pack the key offsets into one integer (64 / D bits per axis) when the extent allows, so
    // the sort compares one word; (packed key, index) pairs sort in lexicographic key order.
    constexpr int kBits = 64 / D;
    bool packable = true;
    for (int d = 0; d < D && !in.empty(); ++d)
      packable =
          packable && static_cast<std::uint64_t>(hi[d] - lo[d]) < (std::uint64_t{1} << (kBits - 1));
    for (std::size_t i = 0; i < in.size(); ++i) {
      std::uint64_t packed = 0;
      if (packable) {
        for (int d = 0; d < D; ++d)
          packed = (packed << kBits) | static_cast<std::uint64_t>(keys_[i][d] - lo[d]);
      }
      order_[i] = Entry{packed, static_cast<std::uint32_t>(i)};
    }
    auto less = [&](const Entry& a, const Entry& b) {
      if (a.packed != b.packed) return a.packed < b.packed;
      if (!packable) {
        for (int d = 0; d < D; ++d) {
          if (keys_[a.index][d] != keys_[b.index][d]) return keys_[a.index][d] < keys_[b.index][d];
        }
      }
      return a.index < b.index;  // input order inside a voxel keeps the centroid sum deterministic
    };
    std::sort(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(in.size()), less);
    std::size_t n_out = 0;
    std::size_t i = 0;
    while (i < in.size()) {
      const Key& key = keys_[order_[i].index];
      Vec<D> sum = Vec<D>::Zero();
      std::size_t j = i;
      for (; j < in.size() && keys_[order_[j].index] == key; ++j) sum += in[order_[j].index];
      out[n_out++] = sum / static_cast<double>(j - i);
      i = j;
    }
    return n_out;
  }

 private:
  struct Entry {
    std::uint64_t packed;
    std::uint32_t index;
  };
  std::vector<Key> keys_;
  std::vector<Entry> order_;
};

}  // namespace sextant::icp
