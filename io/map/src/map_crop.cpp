#include "sextant/io/map_crop.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace sextant::map_io {
namespace {

// First and last index of `count` once `cut` items are dropped from each end.
void trimmed_range(const std::vector<std::size_t>& count, std::size_t cut, int& lo, int& hi) {
  std::size_t acc = 0;
  lo = 0;
  while (lo + 1 < static_cast<int>(count.size()) &&
         (acc += count[static_cast<std::size_t>(lo)]) <= cut)
    ++lo;
  acc = 0;
  hi = static_cast<int>(count.size()) - 1;
  while (hi > 0 && (acc += count[static_cast<std::size_t>(hi)]) <= cut) --hi;
}

}  // namespace

CellBox known_cells_box(const GridMap& map, std::span<const MapPoint> keep, double margin) {
  CellBox b{map.width, map.height, -1, -1};
  auto include = [&](double fc, double fr) {
    if (!(std::isfinite(fc) && std::isfinite(fr))) return;
    const int c = static_cast<int>(std::clamp(std::floor(fc), 0.0, map.width - 1.0));
    const int r = static_cast<int>(std::clamp(std::floor(fr), 0.0, map.height - 1.0));
    b.c0 = std::min(b.c0, c), b.c1 = std::max(b.c1, c), b.r0 = std::min(b.r0, r),
    b.r1 = std::max(b.r1, r);
  };
  std::vector<std::size_t> per_col(static_cast<std::size_t>(map.width), 0);
  std::vector<std::size_t> per_row(static_cast<std::size_t>(map.height), 0);
  std::size_t known = 0;
  for (int r = 0; r < map.height; ++r)
    for (int c = 0; c < map.width; ++c)
      if (map.at(c, r) >= 0)
        ++per_col[static_cast<std::size_t>(c)], ++per_row[static_cast<std::size_t>(r)], ++known;
  if (known > 0) {
    int kc0 = 0, kc1 = 0, kr0 = 0, kr1 = 0;
    trimmed_range(per_col, known / 1000, kc0, kc1);
    trimmed_range(per_row, known / 1000, kr0, kr1);
    include(kc0, kr0);
    include(kc1, kr1);
  }
  for (const MapPoint& p : keep)
    include((p.x - map.origin_x) / map.resolution, (p.y - map.origin_y) / map.resolution);
  if (b.c1 < 0) return {0, 0, map.width - 1, map.height - 1};  // nothing known: all
  const int m = std::isfinite(margin) && margin > 0.0
                    ? static_cast<int>(std::ceil(margin / map.resolution))
                    : 0;
  b.c0 = std::max(0, b.c0 - m), b.c1 = std::min(map.width - 1, b.c1 + m);
  b.r0 = std::max(0, b.r0 - m), b.r1 = std::min(map.height - 1, b.r1 + m);
  return b;
}

GridMap crop_map(const GridMap& map, const CellBox& box) {
  const int c0 = std::clamp(box.c0, 0, map.width - 1), c1 = std::clamp(box.c1, c0, map.width - 1);
  const int r0 = std::clamp(box.r0, 0, map.height - 1), r1 = std::clamp(box.r1, r0, map.height - 1);
  GridMap out;
  out.resolution = map.resolution;
  // The box's lower-left corner, in the grid frame, carried into the map frame by origin_yaw.
  const double gx = c0 * map.resolution, gy = r0 * map.resolution;
  out.origin_x = map.origin_x + std::cos(map.origin_yaw) * gx - std::sin(map.origin_yaw) * gy;
  out.origin_y = map.origin_y + std::sin(map.origin_yaw) * gx + std::cos(map.origin_yaw) * gy;
  out.origin_yaw = map.origin_yaw;
  out.resize(c1 - c0 + 1, r1 - r0 + 1);
  for (int r = r0; r <= r1; ++r)
    std::copy_n(map.cells.begin() + static_cast<std::ptrdiff_t>(map.index(c0, r)), out.width,
                out.cells.begin() + static_cast<std::ptrdiff_t>(out.index(0, r - r0)));
  return out;
}

}  // namespace sextant::map_io
