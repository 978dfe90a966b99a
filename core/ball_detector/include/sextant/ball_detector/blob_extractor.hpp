#pragma once
// 8-connected components of a 0/1 byte mask by breadth-first flood fill with a preallocated
// queue (one int32 per pixel of the largest image). Keeps the `out.size()` largest blobs of at
// least min_area pixels, largest first. Visited pixels are marked 2 in the mask. No allocation.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "sextant/ball_detector/detection.hpp"

namespace sextant::ball_detector {

class BlobExtractor {
 public:
  explicit BlobExtractor(std::size_t max_pixels) : queue_(max_pixels) {}

  // score(x, y) -> double: per-pixel log-likelihood summed into Detection::score (as a mean).
  // Returns the number of detections written to out. blobs_seen() counts every component found.
  template <typename ScoreFn>
  int extract(std::uint8_t* mask, int w, int h, int min_area, std::span<Detection> out,
              ScoreFn&& score) noexcept {
    int count = 0;
    blobs_ = 0;
    for (int y0 = 0; y0 < h; ++y0) {
      for (int x0 = 0; x0 < w; ++x0) {
        const std::int32_t seed = y0 * w + x0;
        if (mask[seed] != 1) continue;
        ++blobs_;
        std::size_t head = 0, tail = 0;
        queue_[tail++] = seed;
        mask[seed] = 2;
        double sx = 0, sy = 0, ss = 0;
        int n = 0, minx = x0, maxx = x0, miny = y0, maxy = y0;
        while (head < tail) {
          const std::int32_t p = queue_[head++];
          const int x = p % w, y = p / w;
          sx += x;
          sy += y;
          ss += score(x, y);
          ++n;
          minx = x < minx ? x : minx;
          maxx = x > maxx ? x : maxx;
          miny = y < miny ? y : miny;
          maxy = y > maxy ? y : maxy;
          for (int dy = -1; dy <= 1; ++dy) {
            const int yy = y + dy;
            if (yy < 0 || yy >= h) continue;
            for (int dx = -1; dx <= 1; ++dx) {
              const int xx = x + dx;
              if (xx < 0 || xx >= w) continue;
              const std::int32_t q = yy * w + xx;
              if (mask[q] == 1) {
                mask[q] = 2;
                queue_[tail++] = q;
              }
            }
          }
        }
        if (n < min_area || out.empty()) continue;
        Detection d;
        d.area = n;
        d.u = sx / n + 0.5;
        d.v = sy / n + 0.5;
        d.radius = std::sqrt(d.area / 3.14159265358979323846);
        d.score = ss / n;
        d.min_x = minx;
        d.max_x = maxx;
        d.min_y = miny;
        d.max_y = maxy;
        // insert by decreasing area into the bounded output (the smallest falls off when full)
        const std::size_t cap = out.size();
        const std::size_t used = static_cast<std::size_t>(count);
        std::size_t pos = 0;
        while (pos < used && out[pos].area >= d.area) ++pos;
        if (pos == cap) continue;
        const std::size_t end = used < cap ? used : cap - 1;  // last element kept after the shift
        std::move_backward(out.begin() + static_cast<std::ptrdiff_t>(pos),
                           out.begin() + static_cast<std::ptrdiff_t>(end),
                           out.begin() + static_cast<std::ptrdiff_t>(end + 1));
        out[pos] = d;
        if (used < cap) ++count;
      }
    }
    return count;
  }

  [[nodiscard]] int blobs_seen() const noexcept { return blobs_; }

 private:
  std::vector<std::int32_t> queue_;
  int blobs_ = 0;
};

}  // namespace sextant::ball_detector
