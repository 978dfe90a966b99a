// 4-connected integer Bresenham with sub-cell end points (bresenham.hpp) against an oracle that
// merges the exact boundary-crossing events of the segment (128-bit cross-multiplication), on
// seeded random rays in all directions, plus corners, edges, zero length and the exact DDA.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <utility>
#include <vector>

#include "sextant/occupancy_grid/bresenham.hpp"
#include "sextant/occupancy_grid/grid_dda.hpp"

namespace og = sextant::occupancy_grid;
using Cells = std::vector<std::pair<int, int>>;

namespace {
constexpr std::int64_t S = og::kSubCell;

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

// Oracle: every x and y cell boundary the segment crosses, as the exact fraction t = num / den
// of the segment, sorted (ties: y first, as the traversal), then walked from the start cell.
Cells oracle(std::int64_t U0, std::int64_t V0, std::int64_t U1, std::int64_t V1) {
  const std::int64_t c0 = floor_div(U0, S), r0 = floor_div(V0, S), c1 = floor_div(U1, S),
                     r1 = floor_div(V1, S);
  struct Ev {
    std::int64_t num, den;
    bool y;
  };
  std::vector<Ev> ev;
  const std::int64_t ax = U1 > U0 ? U1 - U0 : U0 - U1, ay = V1 > V0 ? V1 - V0 : V0 - V1;
  for (std::int64_t c = c0; c != c1; c += (c1 > c0 ? 1 : -1)) {
    const std::int64_t b = c1 > c0 ? (c + 1) * S : c * S;  // boundary left when moving on
    ev.push_back({c1 > c0 ? b - U0 : U0 - b, ax, false});
  }
  for (std::int64_t r = r0; r != r1; r += (r1 > r0 ? 1 : -1)) {
    const std::int64_t b = r1 > r0 ? (r + 1) * S : r * S;
    ev.push_back({r1 > r0 ? b - V0 : V0 - b, ay, true});
  }
  std::stable_sort(ev.begin(), ev.end(), [](const Ev& a, const Ev& b) {
    const __int128 l = static_cast<__int128>(a.num) * b.den,
                   r = static_cast<__int128>(b.num) * a.den;
    if (l != r) return l < r;
    return a.y && !b.y;
  });
  Cells out;
  std::int64_t c = c0, r = r0;
  for (const Ev& e : ev) {
    out.emplace_back(static_cast<int>(c), static_cast<int>(r));
    if (e.y)
      r += r1 > r0 ? 1 : -1;
    else
      c += c1 > c0 ? 1 : -1;
  }
  return out;
}

Cells traced(std::int64_t U0, std::int64_t V0, std::int64_t U1, std::int64_t V1) {
  Cells out;
  const double k = static_cast<double>(S);
  og::bresenham4_visit(U0 / k, V0 / k, U1 / k, V1 / k,
                       [&](int x, int y) { out.emplace_back(x, y); });
  return out;
}
}  // namespace

TEST(MapperBresenham4, ZeroLengthAndSameCellVisitNothing) {
  EXPECT_TRUE(traced(5 * S + 3, 7 * S + 9, 5 * S + 3, 7 * S + 9).empty());
  EXPECT_TRUE(traced(5 * S + 3, 7 * S + 9, 5 * S + 200, 7 * S + 1).empty());
}

TEST(MapperBresenham4, EdgesCornersAndNegativeCoordinates) {
  const std::int64_t h = S / 2;
  // Axis-aligned, both directions, from cell centres.
  EXPECT_EQ(traced(h, h, 4 * S + h, h), (Cells{{0, 0}, {1, 0}, {2, 0}, {3, 0}}));
  EXPECT_EQ(traced(h, h, h, -3 * S + h), (Cells{{0, 0}, {0, -1}, {0, -2}}));
  // Exact diagonal through the corners: ties step y first.
  EXPECT_EQ(traced(h, h, 2 * S + h, 2 * S + h), (Cells{{0, 0}, {0, 1}, {1, 1}, {1, 2}}));
  // Start exactly on a cell boundary, going negative.
  EXPECT_EQ(traced(0, h, -2 * S - 1, h), (Cells{{0, 0}, {-1, 0}, {-2, 0}}));
  for (const auto& [a, b, c, d] :
       std::vector<std::array<std::int64_t, 4>>{{h, h, 2 * S + h, 2 * S + h},
                                                {0, 0, -3 * S, -3 * S},
                                                {-5 * S + 1, 7 * S - 1, 9 * S, -4 * S},
                                                {3, 250, 3, -2000},
                                                {-1, -1, 5000, -1}})
    EXPECT_EQ(traced(a, b, c, d), oracle(a, b, c, d)) << a << " " << b << " " << c << " " << d;
}

TEST(MapperBresenham4, MatchesExactCrossingOracleOnRandomRays) {
  std::mt19937_64 rng(20261212);
  std::uniform_int_distribution<std::int64_t> start(-300 * S, 300 * S), len(-700 * S, 700 * S),
      small(-3 * S, 3 * S);
  for (int i = 0; i < 4000; ++i) {
    const std::int64_t U0 = start(rng), V0 = start(rng);
    // Every fourth ray short (near-degenerate directions); end points on an x border, a y border
    // or a corner (the t = 1 ties discussed at bresenham4_visit when an axis steps negatively).
    std::int64_t U1 = U0 + (i % 4 == 0 ? small(rng) : len(rng)),
                 V1 = V0 + (i % 4 == 0 ? small(rng) : len(rng));
    if (i % 8 == 1 || i % 8 == 3) U1 = floor_div(U1, S) * S;
    if (i % 8 == 5 || i % 8 == 3 || i % 16 == 4) V1 = floor_div(V1, S) * S;
    const Cells got = traced(U0, V0, U1, V1);
    ASSERT_EQ(got, oracle(U0, V0, U1, V1))
        << "ray " << i << ": " << U0 << " " << V0 << " " << U1 << " " << V1;
    // 4-connected, |dc| + |dr| cells, the last one next to the end cell.
    const int c1 = static_cast<int>(floor_div(U1, S)), r1 = static_cast<int>(floor_div(V1, S));
    ASSERT_EQ(got.size(),
              static_cast<std::size_t>(std::abs(c1 - static_cast<int>(floor_div(U0, S))) +
                                       std::abs(r1 - static_cast<int>(floor_div(V0, S)))));
    for (std::size_t k = 1; k < got.size(); ++k)
      ASSERT_EQ(
          std::abs(got[k].first - got[k - 1].first) + std::abs(got[k].second - got[k - 1].second),
          1);
    if (!got.empty()) {
      ASSERT_EQ(std::abs(got.back().first - c1) + std::abs(got.back().second - r1), 1);
    }
  }
}

// Against the floating-point exact traversal (grid_dda.hpp) on arbitrary real end points: they
// differ only where the segment passes within the 1/65536-cell rounding of a cell corner.
TEST(MapperBresenham4, AgreesWithExactDdaOnRealEndPoints) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> start(-300.0, 300.0), len(-700.0, 700.0);
  int identical = 0;
  const int n = 5000;
  std::size_t cells = 0, differing_cells = 0;
  for (int i = 0; i < n; ++i) {
    const double u0 = start(rng), v0 = start(rng), u1 = u0 + len(rng), v1 = v0 + len(rng);
    Cells a, b;
    og::bresenham4_visit(u0, v0, u1, v1, [&](int x, int y) { a.emplace_back(x, y); });
    og::dda_visit(u0, v0, u1, v1, [&](int x, int y) { b.emplace_back(x, y); });
    ASSERT_EQ(a.size(), b.size());
    identical += a == b;
    cells += a.size();
    for (std::size_t k = 0; k < a.size(); ++k) differing_cells += a[k] != b[k];
  }
  std::printf("bresenham4 vs exact DDA: %d / %d rays identical, %zu of %zu cells differ\n",
              identical, n, differing_cells, cells);
  EXPECT_GE(identical, n * 9 / 10);
  EXPECT_LE(differing_cells * 1000, cells);  // < 0.1% of the cells
}

// line4_state_entering_row (the multi-threaded grid's entry into a row band) against taking the
// steps: for every row m of random segments (axis-parallel ones, end points on borders and
// far-reaching ones included), the visit index, x steps and decision value where the walk first
// stands m rows from its start; past the last row, the end of the walk.
namespace {
// Seeded segments for the row tests: random, horizontal, vertical, starting on a border or a
// corner, along a border, nearly horizontal, with a start row that ends exactly on a y border,
// and near the coordinate limits (every 300th).
std::vector<og::LineSteps4> row_test_segments(std::uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> start(-300.0, 300.0), len(-700.0, 700.0);
  std::vector<og::LineSteps4> out;
  for (int i = 0; i < count; ++i) {
    double u0 = start(rng), v0 = start(rng), u1 = u0 + len(rng), v1 = v0 + len(rng);
    if (i % 7 == 1) v1 = v0;                                             // horizontal: no y step
    if (i % 7 == 2) u1 = u0;                                             // vertical: no x step
    if (i % 7 == 3) u0 = std::floor(u0);                                 // start on an x border
    if (i % 7 == 4) v0 = std::floor(v0);                                 // start on a y border
    if (i % 7 == 5) v1 = v0 + (i % 2 ? 0.3 : -0.3) * (u1 - u0) / 700.0;  // nearly horizontal
    if (i % 11 == 8) {                                                   // start on a corner
      u0 = std::floor(u0);
      v0 = std::floor(v0);
    }
    if (i % 13 == 9) u1 = u0 = std::floor(u0);  // vertical along an x border
    if (i % 19 == 11) {  // from a corner, +x and -y, |dx| a multiple of |dy|: d0 = add_x
      u0 = std::floor(u0);
      v0 = std::floor(v0);
      const double dy = 1.0 + std::floor(std::abs(len(rng)) / 35.0);
      u1 = u0 + dy * (1.0 + std::floor(std::abs(len(rng)) / 100.0));
      v1 = v0 - dy;
    }
    if (i % 17 == 10) {  // from a cell centre with |dx| an odd multiple of |dy|: d0 = -k add_x
      u0 = std::floor(u0) + 0.5;
      v0 = std::floor(v0) + 0.5;
      const double dy = 1.0 + std::floor(std::abs(len(rng)) / 35.0);
      const double dx = dy * (2.0 * std::floor(std::abs(len(rng)) / 100.0) + 1.0);
      u1 = u0 + (i % 2 ? dx : -dx);
      v1 = v0 + (i % 4 < 2 ? dy : -dy);
    }
    if (i % 300 == 6) {  // near the coordinate limits: 128-bit products
      u0 = 4.0e6 * (start(rng) / 300.0);
      v0 = -4.0e6 * (start(rng) / 300.0);
      u1 = u0 + 1400.0 * len(rng);
      v1 = v0 - 1400.0 * len(rng);
    }
    const int c0 = static_cast<int>(std::floor(u0)), r0 = static_cast<int>(std::floor(v0));
    const int c1 = static_cast<int>(std::floor(u1)), r1 = static_cast<int>(std::floor(v1));
    out.push_back(og::make_line_steps4(u0, v0, u1, v1, c0, r0, c1, r1, 1));
  }
  return out;
}
}  // namespace

TEST(MapperBresenham4, RowEntryStateMatchesStepping) {
  const std::vector<og::LineSteps4> segments = row_test_segments(20261218, 3000);
  int checked = 0;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const og::LineSteps4& s = segments[i];
    const int n = s.nx + s.ny;
    // Stepping: the first visit of every row offset.
    std::vector<og::Line4State> first(static_cast<std::size_t>(s.ny) + 1);
    std::int64_t d = s.d0;
    int kx = 0, ky = 0;
    first[0] = {0, 0, d};
    for (int j = 0; j < n; ++j) {
      if (d < 0) {
        ++kx;
        d += s.add_x;
      } else {
        ++ky;
        d -= s.sub_y;
      }
      if (ky <= s.ny && first[static_cast<std::size_t>(ky)].visit == 0 && ky > 0)
        first[static_cast<std::size_t>(ky)] = {j + 1, kx, d};
    }
    // The n-th step comes after the last visit, never taken by a walk; a segment from a corner to
    // a corner can take it on the axis without steps left (a tie at t = 1, bresenham.hpp).
    ASSERT_EQ(kx + ky, n);
    ASSERT_TRUE(kx == s.nx || (kx == s.nx - 1 && ky == s.ny + 1)) << "ray " << i;
    for (int m = -1; m <= s.ny + 1; ++m) {
      const og::Line4State got = og::line4_state_entering_row(s, m);
      if (m <= 0) {
        ASSERT_EQ(got.visit, 0);
        ASSERT_EQ(got.d, s.d0);
      } else if (m > s.ny) {
        ASSERT_EQ(got.visit, n) << "ray " << i;
      } else {
        const og::Line4State want = first[static_cast<std::size_t>(m)];
        ASSERT_EQ(got.visit, want.visit) << "ray " << i << " row " << m;
        ASSERT_EQ(got.x_steps, want.x_steps) << "ray " << i << " row " << m;
        ASSERT_EQ(got.d, want.d) << "ray " << i << " row " << m;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 300000);
}

// The row-by-row form (Line4Rows): the x steps of every row and the decision value before every
// y step, against taking the steps one by one.
TEST(MapperBresenham4, RowRunsMatchStepping) {
  const std::vector<og::LineSteps4> segments = row_test_segments(20261219, 3000);
  int rows_checked = 0, border_starts = 0, border_entries = 0;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const og::LineSteps4& s = segments[i];
    if (s.ny == 0) continue;  // one row: nothing to recur
    // Stepping: x steps per row, d just before each y step.
    std::vector<std::int64_t> x_steps(static_cast<std::size_t>(s.ny) + 2, 0), before_y;
    std::int64_t d = s.d0;
    std::size_t row = 0;
    for (int j = 0; j < s.nx + s.ny; ++j) {
      if (d < 0) {
        ++x_steps[row];
        d += s.add_x;
      } else {
        before_y.push_back(d);
        ++row;
        d -= s.sub_y;
      }
    }
    // The last y step may be the never-taken n-th step (see RowEntryStateMatchesStepping).
    ASSERT_TRUE(before_y.size() == static_cast<std::size_t>(s.ny) ||
                before_y.size() == static_cast<std::size_t>(s.ny) + 1)
        << "ray " << i;
    const og::Line4Rows rows = og::make_line4_rows(s);
    // Entered at any row, as the grid and its threads do (line4_row_entry): where it applies,
    // the row's x steps and the next t; it may refuse only the first row after a border start
    // (or the rows of a vertical segment, whose t stays add_x; the grid walks those cell by
    // cell as steep).
    for (int m = 0; m < s.ny; m += 1 + m / 40) {
      std::int64_t k = 0, t = 0;
      const og::Line4State in = og::line4_state_entering_row(s, m);
      if (!og::line4_row_entry(s, rows, in, k, t)) {
        ASSERT_TRUE(m <= 1 || s.sub_y == 0) << "ray " << i << " row " << m;
        ++border_entries;
        continue;
      }
      ASSERT_EQ(k, x_steps[static_cast<std::size_t>(m)]) << "ray " << i << " row " << m;
      ASSERT_EQ(t, before_y[static_cast<std::size_t>(m)]) << "ray " << i << " row " << m;
    }
    const std::int64_t k0 = og::line4_start_row_x_steps(s);
    ASSERT_EQ(k0, x_steps[0]) << "ray " << i;
    std::int64_t t = s.d0 + k0 * s.add_x;
    ASSERT_EQ(t, before_y[0]) << "ray " << i;
    if (t >= s.add_x) {  // the start on a border (see bresenham.hpp): no x step in its row
      ASSERT_EQ(k0, 0) << "ray " << i;
      ++border_starts;
      continue;
    }
    for (int m = 1; m <= s.ny; ++m) {
      const std::int64_t k = og::line4_next_row(rows, t);
      if (m < s.ny) {
        ASSERT_EQ(k, x_steps[static_cast<std::size_t>(m)]) << "ray " << i << " row " << m;
        ASSERT_EQ(t, before_y[static_cast<std::size_t>(m)]) << "ray " << i << " row " << m;
      } else {  // the last row ends at the end cell, before its remaining x steps
        ASSERT_GE(k, x_steps[static_cast<std::size_t>(m)]) << "ray " << i;
      }
      ++rows_checked;
    }
  }
  EXPECT_GT(rows_checked, 300000);
  EXPECT_GT(border_entries, 10);
  std::printf("rows checked %d, border starts without the recurrence %d, entries at t = add_x %d\n",
              rows_checked, border_starts, border_entries);
}
