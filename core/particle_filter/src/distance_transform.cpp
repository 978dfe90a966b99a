#include "sextant/particle_filter/distance_transform.hpp"

#include <algorithm>
#include <limits>

namespace sextant::particle_filter {

void distance_transform_1d(const float* f, int n, float* d, int* v, float* z) noexcept {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  // Lower envelope of the parabolas y = (q - p)^2 + f[p] for the finite f[p].
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!(f[q] < kInf)) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -kInf;
      z[1] = kInf;
      continue;
    }
    // Intersection of parabola q with parabola v[k] (FH eq. in section 2.1).
    float s = 0.0f;
    for (;;) {
      const int p = v[k];
      s = ((f[q] + static_cast<float>(q) * q) - (f[p] + static_cast<float>(p) * p)) /
          (2.0f * static_cast<float>(q - p));
      if (s <= z[k] && k > 0) {
        --k;
      } else {
        break;
      }
    }
    if (s <= z[k]) {  // k == 0 and the new parabola dominates everywhere
      v[0] = q;
      z[0] = -kInf;
      z[1] = kInf;
      continue;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  if (k < 0) {
    std::fill(d, d + n, kInf);
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < static_cast<float>(q)) ++j;
    const float dq = static_cast<float>(q - v[j]);
    d[q] = dq * dq + f[v[j]];
  }
}

std::vector<float> squared_distance_transform_2d(std::span<const std::uint8_t> obstacle, int width,
                                                 int height) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const std::size_t cells = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  std::vector<float> out(cells, kInf);
  if (width <= 0 || height <= 0 || obstacle.size() < cells) return out;
  const int n = std::max(width, height);
  std::vector<float> f(static_cast<std::size_t>(n)), d(static_cast<std::size_t>(n));
  std::vector<int> v(static_cast<std::size_t>(n));
  std::vector<float> z(static_cast<std::size_t>(n) + 1);
  // Columns: f = 0 on obstacles, +inf elsewhere.
  for (int c = 0; c < width; ++c) {
    for (int r = 0; r < height; ++r) {
      f[static_cast<std::size_t>(r)] =
          obstacle[static_cast<std::size_t>(r) * static_cast<std::size_t>(width) +
                   static_cast<std::size_t>(c)]
              ? 0.0f
              : kInf;
    }
    distance_transform_1d(f.data(), height, d.data(), v.data(), z.data());
    for (int r = 0; r < height; ++r) {
      out[static_cast<std::size_t>(r) * static_cast<std::size_t>(width) +
          static_cast<std::size_t>(c)] = d[static_cast<std::size_t>(r)];
    }
  }
  // Rows, on the column result.
  for (int r = 0; r < height; ++r) {
    float* row = out.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(width);
    std::copy(row, row + width, f.data());
    distance_transform_1d(f.data(), width, row, v.data(), z.data());
  }
  return out;
}

}  // namespace sextant::particle_filter
