#pragma once
// Integer Bresenham line traversal between two grid cells (Bresenham 1965, "Algorithm for
// computer control of a digital plotter", all octants by symmetry).
//
// Visits the cells strictly before the end cell: (x0, y0) first, (x1, y1) excluded, so a
// zero-length line visits nothing. Along the major axis (the larger of |dx|, |dy|, x on ties)
// step k in [0, n) visits minor offset round_half_up(k * |d_minor| / n) (in magnitude, towards
// the end cell), i.e. floor((2 k |d_minor| + n) / (2 n)). This is the classic decision variable
// e_k = 2 k |d_minor| - (2 m_k - 1) n, stepping the minor axis when e >= 0.
#include <cstdint>
#include <cstdlib>

namespace sextant::occupancy_grid {

// Parameters of one traced line, precomputed once per ray.
struct LineSteps {
  int n = 0;            // cells visited (= max(|dx|, |dy|))
  int major_step = 0;   // index delta of one major-axis step
  int minor_step = 0;   // index delta of one minor-axis step
  std::int64_t d_minor2 = 0;  // 2 |d_minor|
  std::int64_t d_major2 = 0;  // 2 n
  std::int64_t err0 = 0;      // initial decision variable: 2 |d_minor| - n  (before step 0 -> 1)
};

// Steps for a line from (x0, y0) to (x1, y1) in a row-major grid with `stride` cells per row.
// Index deltas use the stride, so the same LineSteps drives both (x, y) and linear indices.
[[nodiscard]] inline LineSteps make_line_steps(int x0, int y0, int x1, int y1,
                                               std::int64_t stride) noexcept {
  const int dx = x1 - x0;
  const int dy = y1 - y0;
  const int ax = std::abs(dx);
  const int ay = std::abs(dy);
  const int sx = dx >= 0 ? 1 : -1;
  const int sy = dy >= 0 ? 1 : -1;
  LineSteps s;
  if (ax >= ay) {
    s.n = ax;
    s.major_step = sx;
    s.minor_step = static_cast<int>(sy * stride);
    s.d_minor2 = 2 * static_cast<std::int64_t>(ay);
  } else {
    s.n = ay;
    s.major_step = static_cast<int>(sy * stride);
    s.minor_step = sx;
    s.d_minor2 = 2 * static_cast<std::int64_t>(ax);
  }
  s.d_major2 = 2 * static_cast<std::int64_t>(s.n);
  s.err0 = s.d_minor2 - s.n;
  return s;
}

// Calls visit(x, y) for every cell of the line from (x0, y0) to (x1, y1), end cell excluded.
template <class Visit>
inline void bresenham_visit(int x0, int y0, int x1, int y1, Visit&& visit) {
  const int dx = x1 - x0;
  const int dy = y1 - y0;
  const bool x_major = std::abs(dx) >= std::abs(dy);
  const int sx = dx >= 0 ? 1 : -1;
  const int sy = dy >= 0 ? 1 : -1;
  const int n = x_major ? std::abs(dx) : std::abs(dy);
  const std::int64_t d_minor2 = 2 * static_cast<std::int64_t>(x_major ? std::abs(dy) : std::abs(dx));
  const std::int64_t d_major2 = 2 * static_cast<std::int64_t>(n);
  std::int64_t err = d_minor2 - n;
  int x = x0;
  int y = y0;
  for (int k = 0; k < n; ++k) {
    visit(x, y);
    if (err >= 0) {
      if (x_major) y += sy; else x += sx;
      err -= d_major2;
    }
    err += d_minor2;
    if (x_major) x += sx; else y += sy;
  }
}

}  // namespace sextant::occupancy_grid
