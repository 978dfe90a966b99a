#include "sextant/ball_detector/binary_morphology.hpp"

#include <algorithm>

namespace sextant::ball_detector {
namespace {

// out = min (is_min) or max over the clipped 1D window, rows then columns.
template <bool kMin>
void filter_square(std::uint8_t* mask, std::uint8_t* tmp, int w, int h, int r) noexcept {
  auto op = [](std::uint8_t a, std::uint8_t b) { return kMin ? std::min(a, b) : std::max(a, b); };
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* in = mask + static_cast<std::ptrdiff_t>(y) * w;
    std::uint8_t* out = tmp + static_cast<std::ptrdiff_t>(y) * w;
    for (int x = 0; x < w; ++x) out[x] = in[x];
    for (int d = 1; d <= r; ++d) {
      for (int x = 0; x + d < w; ++x) out[x] = op(out[x], in[x + d]);
      for (int x = d; x < w; ++x) out[x] = op(out[x], in[x - d]);
    }
  }
  for (int y = 0; y < h; ++y) {
    std::uint8_t* out = mask + static_cast<std::ptrdiff_t>(y) * w;
    const int y0 = std::max(0, y - r), y1 = std::min(h - 1, y + r);
    const std::uint8_t* first = tmp + static_cast<std::ptrdiff_t>(y0) * w;
    for (int x = 0; x < w; ++x) out[x] = first[x];
    for (int yy = y0 + 1; yy <= y1; ++yy) {
      const std::uint8_t* row = tmp + static_cast<std::ptrdiff_t>(yy) * w;
      for (int x = 0; x < w; ++x) out[x] = op(out[x], row[x]);
    }
  }
}

}  // namespace

void erode_square(std::uint8_t* mask, std::uint8_t* scratch, int width, int height,
                  int radius) noexcept {
  if (radius > 0) filter_square<true>(mask, scratch, width, height, radius);
}

void dilate_square(std::uint8_t* mask, std::uint8_t* scratch, int width, int height,
                   int radius) noexcept {
  if (radius > 0) filter_square<false>(mask, scratch, width, height, radius);
}

}  // namespace sextant::ball_detector
