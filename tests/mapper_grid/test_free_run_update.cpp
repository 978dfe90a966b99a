// free_rows (free_run_update.hpp), the row-by-row once-per-scan miss update of a 4-connected
// walk, against the walk taken one cell at a time with the scalar update, on seeded random
// cells, stamps, segments, start rows and writable ranges [lo, hi): every cell and stamp of the
// arrays (inside the range but off the walk too, where the eight-cell windows write back what
// they read) and the count of cells updated.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "sextant/occupancy_grid/bresenham.hpp"
#include "sextant/occupancy_grid/free_run_update.hpp"

namespace og = sextant::occupancy_grid;

namespace {

constexpr int kWidth = 53, kHeight = 41;

struct Case {
  std::vector<std::int16_t> cells;
  std::vector<std::uint8_t> stamps;
};

}  // namespace

TEST(MapperFreeRows, MatchCellByCellUpdate) {
  std::mt19937_64 rng(20261219);
  std::uniform_real_distribution<double> pos(0.0, 1.0);
  std::uniform_int_distribution<int> raw(-1992, 3476), scan_d(1, 255), bit(0, 1);
  const og::MissUpdate u0{-405 * 4, -1992 * 4 + 2, 1};
  const std::size_t n_cells = static_cast<std::size_t>(kWidth) * kHeight;
  int walks = 0, windows_near_edge = 0, corner_entries = 0;
  std::uint64_t updated_total = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    og::MissUpdate u = u0;
    u.scan = static_cast<std::uint8_t>(scan_d(rng));
    // Stamps never exceed the scan's (free_run_update.hpp relies on it); a third already hold it.
    Case a;
    a.cells.resize(n_cells);
    a.stamps.resize(n_cells);
    std::uniform_int_distribution<int> stamp_d(0, u.scan);
    for (std::size_t i = 0; i < n_cells; ++i) {
      a.cells[i] = static_cast<std::int16_t>(raw(rng) * 4 + 2 * bit(rng));
      a.stamps[i] = static_cast<std::uint8_t>(i % 3 == 0 ? u.scan : stamp_d(rng));
    }
    // A segment inside the map, x-major or one row (the grid's row walks), sub-cell ends.
    double u_a = 0.01 + pos(rng) * (kWidth - 0.02), v_a = 0.01 + pos(rng) * (kHeight - 0.02);
    double u_b = 0.01 + pos(rng) * (kWidth - 0.02), v_b = 0.01 + pos(rng) * (kHeight - 0.02);
    if (trial % 11 == 3) {  // from a cell corner, +x and -y, |dx| a multiple of |dy|
      u_a = std::floor(u_a * 0.5);
      v_a = std::floor(v_a * 0.5) + 20.0;
      const double dy = 1.0 + trial % 5;
      u_b = u_a + dy * (1.0 + trial % 3);
      v_b = v_a - dy;
    }
    if (trial % 5 == 0) v_b = v_a;                               // one row
    if (trial % 5 == 1) v_b = v_a + (v_b - v_a) * 0.1;           // long rows
    if (trial % 7 == 2) u_b = trial % 2 ? kWidth - 0.01 : 0.01;  // to the map's side
    const int c0 = static_cast<int>(std::floor(u_a)), r0 = static_cast<int>(std::floor(v_a));
    const int c1 = static_cast<int>(std::floor(u_b)), r1 = static_cast<int>(std::floor(v_b));
    const og::LineSteps4 s = og::make_line_steps4(u_a, v_a, u_b, v_b, c0, r0, c1, r1, kWidth);
    if (s.nx + s.ny == 0 || s.add_x > s.sub_y) continue;
    // Start at the walk's start or at the entry of a later row, as the grid's threads do.
    std::uniform_int_distribution<int> row_d(0, s.ny);
    const int m = trial % 3 == 0 ? 0 : row_d(rng);
    const og::Line4State in = og::line4_state_entering_row(s, m);
    const int count = s.nx + s.ny - in.visit;
    if (count <= 0) continue;
    std::int64_t k = 0, t = 0;
    og::Line4Rows rows;
    if (s.ny == 0) {
      k = count - 1;
    } else {
      rows = og::make_line4_rows(s);
      if (!og::line4_row_entry(s, rows, in, k, t)) {  // the grid steps cell by cell there
        ++corner_entries;
        continue;
      }
    }
    const std::ptrdiff_t p = static_cast<std::ptrdiff_t>(r0) * kWidth + c0 + in.x_steps * s.x_step +
                             static_cast<std::ptrdiff_t>(in.visit - in.x_steps) * s.y_step;
    // Reference: the same visits one at a time.
    Case want = a;
    std::vector<std::ptrdiff_t> visited;
    std::uint64_t want_updated = 0;
    {
      std::ptrdiff_t idx = p;
      std::int64_t d = in.d;
      for (int j = 0; j < count; ++j) {
        visited.push_back(idx);
        want_updated += og::free_run_scalar(want.cells.data(), want.stamps.data(), idx, 1, u);
        if (d < 0) {
          idx += s.x_step;
          d += s.add_x;
        } else {
          idx += s.y_step;
          d -= s.sub_y;
        }
      }
    }
    // A writable range around the visits, sometimes tight (windows near its ends go cell by
    // cell), sometimes the whole map.
    const std::ptrdiff_t vmin = *std::min_element(visited.begin(), visited.end());
    const std::ptrdiff_t vmax = *std::max_element(visited.begin(), visited.end());
    std::ptrdiff_t lo = 0, hi = static_cast<std::ptrdiff_t>(n_cells);
    if (trial % 2 == 1) {
      std::uniform_int_distribution<std::ptrdiff_t> slack(0, trial % 4 == 1 ? 2 : 9);
      lo = std::max<std::ptrdiff_t>(0, vmin - slack(rng));
      hi = std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(n_cells), vmax + 1 + slack(rng));
      if (hi - vmax <= 8) ++windows_near_edge;
    }
    // Only [lo, hi) handed over, in arrays of exactly that size: under ASan (CI) any access
    // outside the range fails, as a write there would race with another thread in the grid.
    std::vector<std::int16_t> range_cells(a.cells.begin() + lo, a.cells.begin() + hi);
    std::vector<std::uint8_t> range_stamps(a.stamps.begin() + lo, a.stamps.begin() + hi);
    const std::ptrdiff_t n_range = hi - lo;
    const std::uint64_t got_updated =
        s.x_step > 0 ? og::free_rows<true>(range_cells.data(), range_stamps.data(), p - lo, k, t,
                                           count, s.y_step, rows, 0, n_range, u)
                     : og::free_rows<false>(range_cells.data(), range_stamps.data(), p - lo, k, t,
                                            count, s.y_step, rows, 0, n_range, u);
    Case got = a;
    std::copy(range_cells.begin(), range_cells.end(), got.cells.begin() + lo);
    std::copy(range_stamps.begin(), range_stamps.end(), got.stamps.begin() + lo);
    ASSERT_EQ(got_updated, want_updated) << "trial " << trial;
    for (std::size_t i = 0; i < n_cells; ++i) {
      ASSERT_EQ(got.cells[i], want.cells[i]) << "trial " << trial << " cell " << i;
      ASSERT_EQ(got.stamps[i], want.stamps[i]) << "trial " << trial << " cell " << i;
    }
    ++walks;
    updated_total += got_updated;
  }
  EXPECT_GT(walks, 1500);
  EXPECT_GT(corner_entries, 10);
  EXPECT_GT(windows_near_edge, 100);
  EXPECT_GT(updated_total, 10000u);
}

// The scalar run by itself against hand-computed cells: a fresh unobserved cell, a cell already
// updated in this scan, a cell at the clamp bound.
TEST(MapperFreeRows, ScalarRunHandComputed) {
  const og::MissUpdate u{-405 * 4, -1992 * 4 + 2, 7};
  std::vector<std::int16_t> cells = {0, static_cast<std::int16_t>(100 * 4 + 2),
                                     static_cast<std::int16_t>(-1900 * 4 + 2)};
  std::vector<std::uint8_t> stamps = {3, 7, 6};
  EXPECT_EQ(og::free_run_scalar(cells.data(), stamps.data(), 0, 3, u), 2u);
  EXPECT_EQ(cells[0], -405 * 4 + 2);   // unobserved prior 0 -> one miss, observed
  EXPECT_EQ(cells[1], 100 * 4 + 2);    // already updated by scan 7: unchanged
  EXPECT_EQ(cells[2], -1992 * 4 + 2);  // clamped at the bound
  EXPECT_EQ(stamps[0], 7);
  EXPECT_EQ(stamps[2], 7);
}
