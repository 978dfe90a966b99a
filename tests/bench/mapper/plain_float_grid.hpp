#pragma once
// Reference baseline for the benchmark only: the textbook float log-odds grid (one float per
// cell, every ray cell updated every time, no per-scan deduplication) traced with the same
// Bresenham: what a textbook grid costs, as a regression guard.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "sextant/occupancy_grid/bresenham.hpp"

namespace sextant::mapper_bench {

class PlainFloatGrid {
 public:
  PlainFloatGrid(int w, int h, double res, double ox, double oy)
      : w_(w), h_(h), res_(res), ox_(ox), oy_(oy), cells_(static_cast<std::size_t>(w) * h, 0.0f) {}
  void clear() { std::fill(cells_.begin(), cells_.end(), 0.0f); }

  // Returns cell updates made. Beams beyond max_range are truncated, no endpoint.
  std::uint64_t insert(double sx, double sy, double sth, const float* ranges, int n, float amin,
                       float ainc, float no_return, double max_range) {
    const float hit = 0.847298f, miss = -0.405465f, lmin = -1.99243f, lmax = 3.4761f;
    const int c0 = static_cast<int>(std::floor((sx - ox_) / res_));
    const int r0 = static_cast<int>(std::floor((sy - oy_) / res_));
    std::uint64_t updates = 0;
    for (int i = 0; i < n; ++i) {
      const float r = ranges[i];
      if (!std::isfinite(r) || r < 0.0f) continue;
      const bool is_hit = r < no_return && r <= max_range;
      const double len = is_hit ? r : max_range;
      const double a = sth + amin + static_cast<double>(i) * ainc;
      const int c1 = static_cast<int>(std::floor((sx + len * std::cos(a) - ox_) / res_));
      const int r1 = static_cast<int>(std::floor((sy + len * std::sin(a) - oy_) / res_));
      occupancy_grid::bresenham_visit(c0, r0, c1, r1, [&](int c, int rr) {
        if (c < 0 || rr < 0 || c >= w_ || rr >= h_) return;
        float& v = cells_[static_cast<std::size_t>(rr) * w_ + c];
        v = std::max(v + miss, lmin);
        ++updates;
      });
      if (is_hit && c1 >= 0 && r1 >= 0 && c1 < w_ && r1 < h_) {
        float& v = cells_[static_cast<std::size_t>(r1) * w_ + c1];
        v = std::min(v + hit, lmax);
        ++updates;
      }
    }
    return updates;
  }
  [[nodiscard]] float at(int c, int r) const {
    return cells_[static_cast<std::size_t>(r) * w_ + c];
  }

 private:
  int w_, h_;
  double res_, ox_, oy_;
  std::vector<float> cells_;
};

}  // namespace sextant::mapper_bench
