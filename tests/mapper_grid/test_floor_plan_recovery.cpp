// A simulated floor plan recovered from simulated scans: analytic ray casting against wall
// segments (no grid involved), scans inserted at 5 cm, cells compared with the plan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "sextant/occupancy_grid/occupancy_grid.hpp"

namespace og = sextant::occupancy_grid;

namespace {
struct Seg {
  double x0, y0, x1, y1;
};
// An 8 m x 6 m room with an inner wall (door gap at y in [3.5, 4.5]) and a 1 m box.
const std::vector<Seg> kWalls = {{0, 0, 8, 0},   {8, 0, 8, 6},   {8, 6, 0, 6}, {0, 6, 0, 0},
                                 {4, 0, 4, 3.5}, {4, 4.5, 4, 6}, {6, 1, 7, 1}, {7, 1, 7, 2},
                                 {7, 2, 6, 2},   {6, 2, 6, 1}};

double cast(double x, double y, double a) {
  const double dx = std::cos(a), dy = std::sin(a);
  double best = std::numeric_limits<double>::infinity();
  for (const Seg& s : kWalls) {
    const double ex = s.x1 - s.x0, ey = s.y1 - s.y0;
    const double den = dx * ey - dy * ex;
    if (std::abs(den) < 1e-12) continue;
    const double t = ((s.x0 - x) * ey - (s.y0 - y) * ex) / den;
    const double u = ((s.x0 - x) * dy - (s.y0 - y) * dx) / den;
    if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
  }
  return best;
}

double dist_to_walls(double x, double y) {
  double best = 1e9;
  for (const Seg& s : kWalls) {
    const double ex = s.x1 - s.x0, ey = s.y1 - s.y0;
    const double t =
        std::clamp(((x - s.x0) * ex + (y - s.y0) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
    best = std::min(best, std::hypot(x - s.x0 - t * ex, y - s.y0 - t * ey));
  }
  return best;
}
bool inside_box(double x, double y) { return x > 6 && x < 7 && y > 1 && y < 2; }
}  // namespace

TEST(MapperFloorPlan, RecoveredMapAgreesWithGroundTruth) {
  og::GridConfig c;
  c.resolution = 0.05;
  c.origin_x = -1.0;
  c.origin_y = -1.0;
  c.width = 200;
  c.height = 160;
  c.max_range = 12.0;
  og::OccupancyGrid g(c);
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> ux(0.3, 7.7), uy(0.3, 5.7), ut(-3.14, 3.14);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<float> ranges(361);
  int scans = 0;
  while (scans < 60) {
    const double x = ux(rng), y = uy(rng), th = ut(rng);
    if (dist_to_walls(x, y) < 0.3 || inside_box(x, y)) continue;
    for (int i = 0; i < 361; ++i) {
      const double a = th - std::numbers::pi / 2 + i * std::numbers::pi / 360;
      ranges[static_cast<std::size_t>(i)] = static_cast<float>(cast(x, y, a) + noise(rng));
    }
    og::ScanView s;
    s.ranges = ranges;
    s.angle_min = static_cast<float>(-std::numbers::pi / 2);
    s.angle_increment = static_cast<float>(std::numbers::pi / 360);
    s.range_max = 30.0f;
    ASSERT_EQ(g.insert_scan({x, y, th}, s).beams_clipped, 0u);
    ++scans;
  }
  // Ground truth per cell centre: occupied within one cell of a wall, free elsewhere inside.
  long observed = 0, agree = 0, occ_gt = 0, occ_found = 0, free_gt = 0, free_seen = 0;
  for (int row = 0; row < c.height; ++row) {
    for (int col = 0; col < c.width; ++col) {
      const double x = g.cell_center_x(col), y = g.cell_center_y(row);
      const bool in_room = x > 0 && x < 8 && y > 0 && y < 6 && !inside_box(x, y);
      const double d = dist_to_walls(x, y);
      const bool wall =
          d < 0.5 * c.resolution * std::sqrt(2.0);    // the wall passes through the cell
      const bool near_wall = d < 1.5 * c.resolution;  // allow one cell of quantisation
      const og::CellState st = g.state(col, row);
      if (wall) {
        ++occ_gt;
        if (st == og::CellState::kOccupied) ++occ_found;
      }
      if (in_room && !near_wall) {
        ++free_gt;
        if (st != og::CellState::kUnknown) ++free_seen;
      }
      if (st == og::CellState::kUnknown || (near_wall && !wall)) continue;
      ++observed;
      if ((st == og::CellState::kOccupied) == wall) ++agree;
    }
  }
  const double agreement = static_cast<double>(agree) / static_cast<double>(observed);
  std::printf(
      "floor plan: %ld observed cells, agreement %.4f; walls found %ld/%ld; interior seen "
      "%ld/%ld\n",
      observed, agreement, occ_found, occ_gt, free_seen, free_gt);
  EXPECT_GE(agreement, 0.97);
  EXPECT_GE(static_cast<double>(occ_found) / static_cast<double>(occ_gt), 0.80);
  EXPECT_GE(static_cast<double>(free_seen) / static_cast<double>(free_gt), 0.95);
  // Nothing outside the room is ever seen: walls are closed except through nothing.
  for (int row = 0; row < c.height; ++row)
    for (int col = 0; col < c.width; ++col) {
      const double x = g.cell_center_x(col), y = g.cell_center_y(row);
      if (dist_to_walls(x, y) > 2 * c.resolution && (x < 0 || x > 8 || y < 0 || y > 6)) {
        ASSERT_FALSE(g.observed(col, row)) << x << "," << y;
      }
    }
}
