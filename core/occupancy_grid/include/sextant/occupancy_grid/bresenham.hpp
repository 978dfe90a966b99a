#pragma once
// Integer Bresenham line traversal between two grid cells (Bresenham 1965, "Algorithm for
// computer control of a digital plotter", all octants by symmetry).
//
// Visits the cells strictly before the end cell: (x0, y0) first, (x1, y1) excluded, so a
// zero-length line visits nothing. Along the major axis (the larger of |dx|, |dy|, x on ties)
// step k in [0, n) visits minor offset round_half_up(k * |d_minor| / n) (in magnitude, towards
// the end cell), i.e. floor((2 k |d_minor| + n) / (2 n)). This is the classic decision variable
// e_k = 2 k |d_minor| - (2 m_k - 1) n, stepping the minor axis when e >= 0.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace sextant::occupancy_grid {

// Parameters of one traced line, precomputed once per ray.
struct LineSteps {
  int n = 0;                  // cells visited (= max(|dx|, |dy|))
  int major_step = 0;         // index delta of one major-axis step
  int minor_step = 0;         // index delta of one minor-axis step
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
  const std::int64_t d_minor2 =
      2 * static_cast<std::int64_t>(x_major ? std::abs(dy) : std::abs(dx));
  const std::int64_t d_major2 = 2 * static_cast<std::int64_t>(n);
  std::int64_t err = d_minor2 - n;
  int x = x0;
  int y = y0;
  for (int k = 0; k < n; ++k) {
    visit(x, y);
    if (err >= 0) {
      if (x_major)
        y += sy;
      else
        x += sx;
      err -= d_major2;
    }
    err += d_minor2;
    if (x_major)
      x += sx;
    else
      y += sy;
  }
}

// 4-connected integer Bresenham with sub-cell end points: the cells the segment from
// (u0, v0) to (u1, v1) [cell units] passes through, |c1 - c0| + |r1 - r0| of them, the start
// cell first, the end cell excluded. Positions are fixed point (kSubCell = 2^16 per cell, floor),
// so all stepping is integer. With ix, iy the steps taken so far and fx, fy the distances from
// the start to the first x / y cell boundary, the segment leaves the current cell through its x
// side first when (fx + ix S) / |DX| < (fy + iy S) / |DY| (S = kSubCell, DX, DY the fixed-point
// extent), i.e. when the decision variable
//   d = (fx + ix S) |DY| - (fy + iy S) |DX|
// is negative (Bresenham's midpoint test generalised to sub-cell starts; Amanatides & Woo 1987
// in integer form; ties step y, as grid_dda.hpp). An x step adds S |DY|, a y step subtracts
// S |DX|. This is the 2D analogue of OctoMap's computeRayKeys, as kExactDda, in integers.
inline constexpr std::int64_t kSubCell = 65536;

// floor(a) for finite |a| < 2^63, inline: std::floor is a libm call here (no SSE4.1 in the
// x86-64 baseline), and the grid takes six per beam.
[[nodiscard]] inline std::int64_t floor_to_int64(double a) noexcept {
  const auto t = static_cast<std::int64_t>(a);  // towards zero
  return t - (static_cast<double>(t) > a ? 1 : 0);
}

struct LineSteps4 {
  int nx = 0, ny = 0;       // x and y steps to take (cells visited = nx + ny)
  int x_step = 0;           // index delta of an x step (+-1)
  std::int64_t y_step = 0;  // index delta of a y step (+-stride)
  std::int64_t add_x = 0;   // S |DY|, added to d by an x step
  std::int64_t sub_y = 0;   // S |DX|, subtracted by a y step
  std::int64_t d0 = 0;      // fx |DY| - fy |DX|
};

// make_line_steps4 (below) from fixed-point end points (kSubCell units, as it rounds them), for
// callers that trace many segments from one start.
[[nodiscard]] inline LineSteps4 make_line_steps4_fixed(std::int64_t U0, std::int64_t V0,
                                                       std::int64_t U1, std::int64_t V1, int c0,
                                                       int r0, int c1, int r1,
                                                       std::int64_t stride) noexcept {
  LineSteps4 s;
  s.nx = std::abs(c1 - c0);
  s.ny = std::abs(r1 - r0);
  // Directions from the fixed-point extent (not the cells): a segment that moves backwards
  // inside its start cell then has its first border at t >= 1, so d never asks for a step on an
  // axis with none to take. Where the cells differ both definitions agree.
  const bool px = U1 >= U0;
  const bool py = V1 >= V0;
  s.x_step = px ? 1 : -1;
  s.y_step = py ? stride : -stride;
  const std::int64_t ax = px ? U1 - U0 : U0 - U1;
  const std::int64_t ay = py ? V1 - V0 : V0 - V1;
  const std::int64_t fx = px ? (c0 + 1) * kSubCell - U0 : U0 - c0 * kSubCell;
  const std::int64_t fy = py ? (r0 + 1) * kSubCell - V0 : V0 - r0 * kSubCell;
  s.add_x = kSubCell * ay;
  s.sub_y = kSubCell * ax;
  s.d0 = fx * ay - fy * ax;
  return s;
}

// A point [cells] in the fixed point of make_line_steps4.
[[nodiscard]] inline std::int64_t to_subcell(double a) noexcept {
  return floor_to_int64(a * kSubCell);
}

// (u0, v0), (u1, v1): end points [cells]; (c0, r0), (c1, r1): their cells (floor). Limits:
// |u|, |v| < 2^22 cells, so |U| < 2^38 and every product stays below 2^56.
[[nodiscard]] inline LineSteps4 make_line_steps4(double u0, double v0, double u1, double v1, int c0,
                                                 int r0, int c1, int r1,
                                                 std::int64_t stride) noexcept {
  return make_line_steps4_fixed(to_subcell(u0), to_subcell(v0), to_subcell(u1), to_subcell(v1), c0,
                                r0, c1, r1, stride);
}

// Where a walk stands when it enters the m-th row from its start (m >= 1 y steps taken),
// without taking the steps: its visit index j, the x steps among them and the decision value
// then. Before its m-th y step the walk has taken m - 1 y steps and as many x steps as it takes
// for d (+add_x per x step, -sub_y per y step, y when d >= 0) to reach 0: the smallest k >= 0
// with d0 + k add_x - (m - 1) sub_y >= 0. Products in 128 bits where 64 could overflow
// ((m - 1) sub_y reaches 2^73 at the coordinate limits). m <= 0 is the start (visit 0); m > ny
// is past the end (j = nx + ny). Tested against stepping (tests/mapper_grid).
struct Line4State {
  int visit = 0;
  int x_steps = 0;
  std::int64_t d = 0;
};
[[nodiscard]] inline Line4State line4_state_entering_row(const LineSteps4& s, int m) noexcept {
  if (m <= 0) return {0, 0, s.d0};
  if (m > s.ny) return {s.nx + s.ny, s.nx, 0};
  // m <= ny means a y border is crossed, so the segment rises: add_x = S |DY| > 0.
  std::int64_t m_sub = 0;
  constexpr std::int64_t kLimit = std::int64_t{1} << 61;
  if (!__builtin_mul_overflow(static_cast<std::int64_t>(m), s.sub_y, &m_sub) && m_sub < kLimit &&
      s.add_x < kLimit) {
    // The common case: m sub_y and add_x below 2^61 keep every term below 2^63 in 64 bits.
    const std::int64_t need = m_sub - s.sub_y - s.d0;
    const std::int64_t k = need > 0 ? (need + s.add_x - 1) / s.add_x : 0;
    const int kx = static_cast<int>(std::min<std::int64_t>(k, s.nx));
    return {kx + m, kx, s.d0 + kx * s.add_x - m_sub};
  }
  const __int128 need = static_cast<__int128>(m - 1) * s.sub_y - s.d0;
  __int128 k = 0;
  if (need > 0) {
    k = need / s.add_x;
    if (k * s.add_x < need) ++k;  // ceil
  }
  const int kx = static_cast<int>(std::min<__int128>(k, s.nx));
  const __int128 d =
      s.d0 + static_cast<__int128>(kx) * s.add_x - static_cast<__int128>(m) * s.sub_y;
  return {kx + m, kx, static_cast<std::int64_t>(d)};
}

// The same walk row by row (a run-slice form): how many x steps each row takes, without a
// division per row. Let t be d just before the y step that enters a row (t >= 0: y steps need
// d >= 0; t < add_x: the x step before it, if any, started below 0, and a row without x steps
// entered at d = t' - sub_y < add_x). The row then takes the fewest k >= 0 x steps with
// t - sub_y + k add_x >= 0, and with sub_y = q add_x + rem (0 <= rem < add_x) that is
// k = q + (t < rem), leaving t' = t - rem + (t < rem ? add_x : 0), again in [0, add_x).
// Requires add_x > 0 (the segment crosses a y border: ny >= 1). Tested against stepping
// (tests/mapper_grid).
struct Line4Rows {
  std::int64_t q = 0, rem = 0, add_x = 1;
};
[[nodiscard]] inline Line4Rows make_line4_rows(const LineSteps4& s) noexcept {
  return {s.sub_y / s.add_x, s.sub_y % s.add_x, s.add_x};
}
// x steps of the row entered by the y step taken at t; advances t to the next row's.
[[nodiscard]] inline std::int64_t line4_next_row(const Line4Rows& r, std::int64_t& t) noexcept {
  const bool below = t < r.rem;
  t += (below ? r.add_x : 0) - r.rem;
  return r.q + (below ? 1 : 0);
}
// The start row's x steps (from d0; add_x > 0): the fewest k >= 0 with d0 + k add_x >= 0. The
// t of the next row is d0 + k add_x; it can reach add_x (then line4_next_row does not apply)
// only when the start lies on a border it leaves through at once (fx = S with fy |DX| = 0).
[[nodiscard]] inline std::int64_t line4_start_row_x_steps(const LineSteps4& s) noexcept {
  return s.d0 < 0 ? (s.add_x - 1 - s.d0) / s.add_x : 0;
}

// The row-by-row state at `in`, the entry of a row (line4_state_entering_row; visit 0, the start,
// included): k, the x steps that row takes, and t for line4_next_row. False where the recurrence
// does not apply: t = add_x, at the first y step after a start on a border (fx = S, fy |DX| = 0),
// where the walk must go step by step. Requires add_x > 0 (ny >= 1).
[[nodiscard]] inline bool line4_row_entry(const LineSteps4& s, const Line4Rows& rows,
                                          const Line4State& in, std::int64_t& k,
                                          std::int64_t& t) noexcept {
  if (in.visit == 0) {
    k = line4_start_row_x_steps(s);
    t = s.d0 + k * s.add_x;
    return t < s.add_x;
  }
  t = in.d + s.sub_y;  // d before the y step that entered the row
  if (t >= s.add_x) return false;
  k = line4_next_row(rows, t);
  return true;
}

// The sign of d alone decides every step, so a walk is one loop of nx + ny iterations: the
// borders the segment crosses at t <= 1 are exactly the nx x and ny y counted ones, and an axis
// with none left has its next border at t >= 1. Such a border can only tie (t = 1, end point on
// the far border of a negatively stepped axis) with the last counted border of the other axis,
// i.e. decide the step after the last visit, which is never taken.
// Calls visit(x, y) for every cell of the 4-connected line, end cell excluded.
template <class Visit>
inline void bresenham4_visit(double u0, double v0, double u1, double v1, Visit&& visit) {
  int x = static_cast<int>(std::floor(u0));
  int y = static_cast<int>(std::floor(v0));
  const int x1 = static_cast<int>(std::floor(u1));
  const int y1 = static_cast<int>(std::floor(v1));
  const LineSteps4 s = make_line_steps4(u0, v0, u1, v1, x, y, x1, y1, 1);
  const int sy = static_cast<int>(s.y_step);
  std::int64_t d = s.d0;
  for (int k = s.nx + s.ny; k > 0; --k) {
    visit(x, y);
    if (d < 0) {
      x += s.x_step;
      d += s.add_x;
    } else {
      y += sy;
      d -= s.sub_y;
    }
  }
}

}  // namespace sextant::occupancy_grid
