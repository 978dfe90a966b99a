// Bresenham traversal against a naive stepping oracle on seeded random rays.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <random>
#include <utility>
#include <vector>

#include "sextant/occupancy_grid/bresenham.hpp"

namespace og = sextant::occupancy_grid;
using Cells = std::vector<std::pair<int, int>>;

namespace {

// Oracle: step k along the major axis and round the exact rational minor position
// k * d_minor / n half away from the start, computed independently with 64-bit integers.
Cells naive_line(int x0, int y0, int x1, int y1) {
  const long long dx = x1 - x0;
  const long long dy = y1 - y0;
  const long long n = std::max(std::llabs(dx), std::llabs(dy));
  Cells out;
  for (long long k = 0; k < n; ++k) {
    auto round_half_up = [&](long long d) {
      // |d| * k / n rounded half up in magnitude, sign of d.
      const long long num = 2 * std::llabs(d) * k + n;
      const long long m = num / (2 * n);
      return d >= 0 ? m : -m;
    };
    long long x, y;
    if (std::llabs(dx) >= std::llabs(dy)) {
      x = x0 + (dx >= 0 ? k : -k);
      y = y0 + round_half_up(dy);
    } else {
      y = y0 + (dy >= 0 ? k : -k);
      x = x0 + round_half_up(dx);
    }
    out.emplace_back(static_cast<int>(x), static_cast<int>(y));
  }
  return out;
}

Cells traced(int x0, int y0, int x1, int y1) {
  Cells out;
  og::bresenham_visit(x0, y0, x1, y1, [&](int x, int y) { out.emplace_back(x, y); });
  return out;
}

// Walks the linear-index form used by the grid's fast path and converts back to (x, y).
Cells traced_linear(int x0, int y0, int x1, int y1, int stride) {
  const og::LineSteps s = og::make_line_steps(x0, y0, x1, y1, stride);
  Cells out;
  long long idx = static_cast<long long>(y0) * stride + x0;
  long long err = s.err0;
  for (int k = 0; k < s.n; ++k) {
    const long long y = idx >= 0 ? idx / stride : -((-idx + stride - 1) / stride);
    out.emplace_back(static_cast<int>(idx - y * stride), static_cast<int>(y));
    const bool step_minor = err >= 0;
    idx += s.major_step + (step_minor ? s.minor_step : 0);
    err += s.d_minor2 - (step_minor ? s.d_major2 : 0);
  }
  return out;
}

}  // namespace

TEST(MapperBresenham, ZeroLengthVisitsNothing) {
  EXPECT_TRUE(traced(5, 7, 5, 7).empty());
  EXPECT_TRUE(traced_linear(5, 7, 5, 7, 100).empty());
}

TEST(MapperBresenham, AxisAndDiagonalEdges) {
  // Horizontal, vertical and 45-degree lines in both directions: exact expectations.
  EXPECT_EQ(traced(0, 0, 3, 0), (Cells{{0, 0}, {1, 0}, {2, 0}}));
  EXPECT_EQ(traced(0, 0, -3, 0), (Cells{{0, 0}, {-1, 0}, {-2, 0}}));
  EXPECT_EQ(traced(0, 0, 0, 3), (Cells{{0, 0}, {0, 1}, {0, 2}}));
  EXPECT_EQ(traced(0, 0, 0, -3), (Cells{{0, 0}, {0, -1}, {0, -2}}));
  EXPECT_EQ(traced(0, 0, 3, 3), (Cells{{0, 0}, {1, 1}, {2, 2}}));
  EXPECT_EQ(traced(0, 0, -3, -3), (Cells{{0, 0}, {-1, -1}, {-2, -2}}));
  EXPECT_EQ(traced(0, 0, 3, -3), (Cells{{0, 0}, {1, -1}, {2, -2}}));
  EXPECT_EQ(traced(0, 0, 1, 0), (Cells{{0, 0}}));
  // Tie at k=1 (exact half): rounds away from the start.
  EXPECT_EQ(traced(0, 0, 2, 1), (Cells{{0, 0}, {1, 1}}));
}

TEST(MapperBresenham, MatchesNaiveSteppingAllOctants) {
  std::mt19937_64 rng(20261212);
  std::uniform_int_distribution<int> coord(-300, 300);
  int octant_count[8] = {};
  for (int trial = 0; trial < 20000; ++trial) {
    const int x0 = coord(rng), y0 = coord(rng);
    // Mix long rays, short rays (ties are frequent there) and exact axis/diagonal rays.
    int x1, y1;
    switch (trial % 4) {
      case 0:
        x1 = coord(rng);
        y1 = coord(rng);
        break;
      case 1:
        x1 = x0 + coord(rng) / 50;
        y1 = y0 + coord(rng) / 50;
        break;
      case 2: {
        const int d = coord(rng);
        x1 = x0 + d;
        y1 = y0 + (trial % 8 < 4 ? d : -d);
        break;
      }
      default:
        x1 = x0 + coord(rng);
        y1 = (trial % 8 < 4) ? y0 : y0 + coord(rng) / 200;
        break;
    }
    const int dx = x1 - x0, dy = y1 - y0;
    const int oct = (dx < 0 ? 4 : 0) + (dy < 0 ? 2 : 0) + (std::abs(dy) > std::abs(dx) ? 1 : 0);
    ++octant_count[oct];
    const Cells expect = naive_line(x0, y0, x1, y1);
    ASSERT_EQ(traced(x0, y0, x1, y1), expect) << x0 << "," << y0 << " -> " << x1 << "," << y1;
    // Linear-index form on a grid big enough that (x, y) maps 1:1 (offset to positive).
    Cells lin = traced_linear(x0 + 1000, y0 + 1000, x1 + 1000, y1 + 1000, 4096);
    for (auto& c : lin) {
      c.first -= 1000;
      c.second -= 1000;
    }
    ASSERT_EQ(lin, expect) << x0 << "," << y0 << " -> " << x1 << "," << y1;
  }
  for (int o = 0; o < 8; ++o) EXPECT_GT(octant_count[o], 500) << "octant " << o;
}

TEST(MapperBresenham, EightConnectedAndEndsNextToEndCell) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> coord(-100, 100);
  for (int trial = 0; trial < 2000; ++trial) {
    const int x0 = coord(rng), y0 = coord(rng), x1 = coord(rng), y1 = coord(rng);
    const Cells c = traced(x0, y0, x1, y1);
    if (c.empty()) {
      EXPECT_TRUE(x0 == x1 && y0 == y1);
      continue;
    }
    EXPECT_EQ(c.front(), std::make_pair(x0, y0));
    for (std::size_t i = 1; i < c.size(); ++i) {
      EXPECT_LE(std::abs(c[i].first - c[i - 1].first), 1);
      EXPECT_LE(std::abs(c[i].second - c[i - 1].second), 1);
    }
    EXPECT_LE(std::abs(c.back().first - x1), 1);
    EXPECT_LE(std::abs(c.back().second - y1), 1);
  }
}
