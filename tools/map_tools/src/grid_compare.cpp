#include "sextant/map_tools/grid_compare.hpp"

#include <cmath>

namespace sextant::map_tools {
namespace {
enum State { kUnknown, kFree, kOcc };
State state_of(std::int8_t v, int thr) { return v < 0 ? kUnknown : (v >= thr ? kOcc : kFree); }
}  // namespace

std::string compare_grids(const map_io::GridMap& a, const map_io::GridMap& b, GridComparison& c,
                          int thr) {
  c = GridComparison{};
  if (a.origin_yaw != 0.0 || b.origin_yaw != 0.0)
    return "rotated grids (origin yaw != 0) are not supported";
  // Cells of B matched from A are marked, so B's remaining known cells count as only_b.
  std::vector<std::uint8_t> seen(b.cells.size(), 0);
  for (int row = 0; row < a.height; ++row) {
    const double y = a.origin_y + (row + 0.5) * a.resolution;
    const int rb = static_cast<int>(std::floor((y - b.origin_y) / b.resolution));
    for (int col = 0; col < a.width; ++col) {
      const double x = a.origin_x + (col + 0.5) * a.resolution;
      const int cb = static_cast<int>(std::floor((x - b.origin_x) / b.resolution));
      const State sa = state_of(a.at(col, row), thr);
      State sb = kUnknown;
      if (b.contains(cb, rb)) {
        sb = state_of(b.at(cb, rb), thr);
        seen[b.index(cb, rb)] = 1;
      }
      if (sa == kUnknown && sb == kUnknown) continue;
      if (sa == kUnknown)
        ++c.only_b;
      else if (sb == kUnknown)
        ++c.only_a;
      else if (sa == kFree)
        (sb == kFree ? c.both_free : c.a_free_b_occupied)++;
      else
        (sb == kOcc ? c.both_occupied : c.a_occupied_b_free)++;
    }
  }
  // B's known cells never reached from A's cell centres (B finer, or outside A).
  if (a.resolution == b.resolution) {
    for (std::size_t i = 0; i < b.cells.size(); ++i)
      if (!seen[i] && b.cells[i] >= 0) ++c.only_b;
  }
  return "";
}

}  // namespace sextant::map_tools
