#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/grid_raycast/grid_raycaster.hpp"

using namespace sextant::grid_raycast;

namespace {

struct TestGrid {
  std::vector<std::int8_t> cells;
  GridView view;
};

TestGrid random_grid(std::mt19937_64& rng, int w, int h, double p_occ, double p_unknown) {
  TestGrid g;
  g.cells.resize(static_cast<std::size_t>(w * h));
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_int_distribution<int> mid(1, 99);
  for (auto& c : g.cells) {
    const double r = u01(rng);
    if (r < p_occ)
      c = 100;
    else if (r < p_occ + p_unknown)
      c = -1;
    else if (r < p_occ + p_unknown + 0.05)
      c = static_cast<std::int8_t>(mid(rng));  // near the threshold
    else
      c = 0;
  }
  std::uniform_real_distribution<double> res(0.03, 0.2), off(-3.0, 3.0), yaw(-M_PI, M_PI);
  g.view =
      GridView{g.cells.data(), w, h, res(rng), off(rng), off(rng), u01(rng) < 0.5 ? 0.0 : yaw(rng)};
  return g;
}

bool blocks(std::int8_t c, const RaycastConfig& cfg) {
  return c >= cfg.occupied_threshold || (c < 0 && cfg.unknown_blocks);
}

// World point -> grid-frame coordinates in metres.
void to_grid(const GridView& g, double x, double y, double& gx, double& gy) {
  const double c = std::cos(g.origin_yaw), s = std::sin(g.origin_yaw);
  gx = c * (x - g.origin_x) + s * (y - g.origin_y);
  gy = -s * (x - g.origin_x) + c * (y - g.origin_y);
}

// Ray (grid frame, metres) against the axis-aligned box of cell (i, j): [t0, t1] or empty.
bool ray_box(const GridView& g, double px, double py, double dx, double dy, int i, int j,
             double& t0, double& t1) {
  t0 = -std::numeric_limits<double>::infinity();
  t1 = std::numeric_limits<double>::infinity();
  const double lo[2] = {i * g.resolution, j * g.resolution};
  const double hi[2] = {(i + 1) * g.resolution, (j + 1) * g.resolution};
  const double p[2] = {px, py}, d[2] = {dx, dy};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0.0) {
      if (p[k] < lo[k] || p[k] >= hi[k]) return false;
      continue;
    }
    double a = (lo[k] - p[k]) / d[k], b = (hi[k] - p[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t0 <= t1;
}

// Oracle 1, exact and brute force: the smallest entry distance over every blocking cell.
struct Oracle {
  double range;
  bool hit;
  double chord;  // length of the ray inside the winning cell
};
Oracle brute_force(const GridView& g, const RaycastConfig& cfg, double x, double y, double angle,
                   double max_range) {
  double px, py;
  to_grid(g, x, y, px, py);
  const double dx = std::cos(angle - g.origin_yaw), dy = std::sin(angle - g.origin_yaw);
  Oracle best{max_range, false, 0.0};
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if (!blocks(g.cells[static_cast<std::size_t>(j * g.width + i)], cfg)) continue;
      double t0, t1;
      if (!ray_box(g, px, py, dx, dy, i, j, t0, t1) || t1 < 0.0) continue;
      const double entry = std::max(t0, 0.0);
      if (entry <= max_range && (!best.hit || entry < best.range))
        best = Oracle{entry, true, t1 - entry};
    }
  }
  return best;
}

// Oracle 2, fine stepping: sample the ray every h metres and report the first blocking sample.
double fine_stepping(const GridView& g, const RaycastConfig& cfg, double x, double y, double angle,
                     double max_range, double h) {
  double px, py;
  to_grid(g, x, y, px, py);
  const double dx = std::cos(angle - g.origin_yaw), dy = std::sin(angle - g.origin_yaw);
  const int n = static_cast<int>(max_range / h);
  for (int k = 0; k <= n; ++k) {
    const double t = k * h;
    const int i = static_cast<int>(std::floor((px + t * dx) / g.resolution));
    const int j = static_cast<int>(std::floor((py + t * dy) / g.resolution));
    if (i < 0 || j < 0 || i >= g.width || j >= g.height) continue;
    if (blocks(g.cells[static_cast<std::size_t>(j * g.width + i)], cfg)) return t;
  }
  return max_range;
}

struct Ray {
  double x, y, angle, max_range;
};
Ray random_ray(std::mt19937_64& rng, const GridView& g) {
  // Start anywhere around the grid, including outside it.
  const double w = g.width * g.resolution, h = g.height * g.resolution;
  std::uniform_real_distribution<double> gx(-0.3 * w, 1.3 * w), gy(-0.3 * h, 1.3 * h),
      ang(-M_PI, M_PI), mr(0.2, 1.5 * std::max(w, h));
  const double lx = gx(rng), ly = gy(rng);
  const double c = std::cos(g.origin_yaw), s = std::sin(g.origin_yaw);
  return Ray{g.origin_x + c * lx - s * ly, g.origin_y + s * lx + c * ly, ang(rng), mr(rng)};
}

TEST(GridRaycast, MatchesExactBruteForceOnRandomMaps) {
  std::mt19937_64 rng(20261212);
  int hits = 0, total = 0;
  for (int m = 0; m < 30; ++m) {
    TestGrid g = random_grid(rng, 10 + m % 17, 8 + (m * 7) % 19, 0.12, 0.08);
    RaycastConfig cfg;
    cfg.unknown_blocks = (m % 3 == 0);
    cfg.occupied_threshold = (m % 2 == 0) ? 65 : 50;
    GridRaycaster caster(cfg);
    ASSERT_EQ(caster.config_error(), "");
    for (int r = 0; r < 300; ++r) {
      const Ray ray = random_ray(rng, g.view);
      const RayHit got = caster.cast(g.view, ray.x, ray.y, ray.angle, ray.max_range);
      const Oracle want = brute_force(g.view, cfg, ray.x, ray.y, ray.angle, ray.max_range);
      ASSERT_TRUE(got.valid);
      ++total;
      hits += want.hit ? 1 : 0;
      if (want.hit && want.chord < 1e-9) continue;  // grazes a corner: either answer is right
      ASSERT_EQ(got.hit, want.hit) << "map " << m << " ray " << r;
      ASSERT_NEAR(got.range, want.range, 1e-9) << "map " << m << " ray " << r;
    }
  }
  EXPECT_GT(hits, total / 3);  // the case mix exercises hits as well as misses
  EXPECT_LT(hits, total);
}

TEST(GridRaycast, AgreesWithFineSteppingOracle) {
  std::mt19937_64 rng(7);
  const double h = 1e-3;  // [m] oracle step
  int checked = 0;
  for (int m = 0; m < 12; ++m) {
    TestGrid g = random_grid(rng, 24, 18, 0.1, 0.0);
    RaycastConfig cfg;
    GridRaycaster caster(cfg);
    for (int r = 0; r < 150; ++r) {
      const Ray ray = random_ray(rng, g.view);
      const RayHit got = caster.cast(g.view, ray.x, ray.y, ray.angle, ray.max_range);
      const double fine = fine_stepping(g.view, cfg, ray.x, ray.y, ray.angle, ray.max_range, h);
      // Sampling can only find a blocking cell at or after the ray truly enters it...
      ASSERT_GE(fine, got.range - 1e-9) << "map " << m << " ray " << r;
      if (!got.hit) {
        ASSERT_EQ(fine, ray.max_range);
        continue;
      }
      // ...and it must find it within one step when the ray spends more than a step inside.
      double px, py, t0, t1;
      to_grid(g.view, ray.x, ray.y, px, py);
      ASSERT_TRUE(ray_box(g.view, px, py, std::cos(ray.angle - g.view.origin_yaw),
                          std::sin(ray.angle - g.view.origin_yaw), got.col, got.row, t0, t1));
      if (t1 - std::max(t0, 0.0) > h && got.range + h <= ray.max_range) {
        ASSERT_LE(fine, got.range + h) << "map " << m << " ray " << r;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 300);
}

// A wall filling column `wall_col` of an otherwise free grid; the range at angle a from a
// point at distance d in front of the wall is d / cos(a) (plane-line intersection).
TEST(GridRaycast, WallAtKnownDistanceFromManyAngles) {
  for (double yaw : {0.0, 0.3, -2.0}) {
    const int w = 200, h = 400, wall_col = 150;
    std::vector<std::int8_t> cells(static_cast<std::size_t>(w * h), 0);
    for (int j = 0; j < h; ++j) cells[static_cast<std::size_t>(j * w + wall_col)] = 100;
    const double res = 0.05;
    GridView g{cells.data(), w, h, res, 1.25, -3.5, yaw};
    GridRaycaster caster;
    // Sensor at grid coordinates (2.345 m, 10.01 m); wall face at x = 7.5 m in the grid frame.
    const double lx = 2.345, ly = 10.01, d = wall_col * res - lx;
    const double x = g.origin_x + std::cos(yaw) * lx - std::sin(yaw) * ly;
    const double y = g.origin_y + std::sin(yaw) * lx + std::cos(yaw) * ly;
    for (int k = -60; k <= 60; ++k) {  // tan(60 deg) * 5.155 m < 9.99 m: stays inside the grid
      const double a = k * M_PI / 180.0;
      const RayHit hit = caster.cast(g, x, y, yaw + a, 30.0);
      ASSERT_TRUE(hit.hit) << k;
      EXPECT_NEAR(hit.range, d / std::cos(a), 1e-9) << "yaw " << yaw << " angle " << k;
      EXPECT_EQ(hit.col, wall_col);
    }
    // Facing away: nothing within range inside a free grid.
    const RayHit away = caster.cast(g, x, y, yaw + M_PI, 1.0);
    EXPECT_FALSE(away.hit);
    EXPECT_EQ(away.range, 1.0);
    // Wall beyond max range.
    const RayHit short_range = caster.cast(g, x, y, yaw, d - 0.01);
    EXPECT_FALSE(short_range.hit);
    EXPECT_EQ(short_range.range, d - 0.01);
  }
}

TEST(GridRaycast, StartInsideOccupiedCellHitsAtZero) {
  std::vector<std::int8_t> cells = {0, 100, 0, 0};
  GridView g{cells.data(), 2, 2, 1.0, 0.0, 0.0, 0.0};
  GridRaycaster caster;
  const RayHit hit = caster.cast(g, 1.5, 0.5, 2.0, 5.0);
  EXPECT_TRUE(hit.hit);
  EXPECT_EQ(hit.range, 0.0);
  EXPECT_EQ(hit.col, 1);
  EXPECT_EQ(hit.row, 0);
}

TEST(GridRaycast, RayFromOutsideIsClippedToTheGrid) {
  std::vector<std::int8_t> cells(10 * 10, 0);
  cells[5 * 10 + 9] = 100;  // cell (9, 5)
  GridView g{cells.data(), 10, 10, 0.1, 0.0, 0.0, 0.0};
  GridRaycaster caster;
  const RayHit hit = caster.cast(g, -2.0, 0.55, 0.0, 10.0);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.range, 2.0 + 0.9, 1e-12);
  const RayHit miss = caster.cast(g, -2.0, 0.55, M_PI, 10.0);  // pointing away from the grid
  EXPECT_FALSE(miss.hit);
  EXPECT_EQ(miss.range, 10.0);
}

TEST(GridRaycast, OutsideAndUnknownPolicies) {
  std::vector<std::int8_t> cells(20 * 10, 0);
  cells[2 * 20 + 15] = -1;  // unknown cell (15, 2)
  GridView g{cells.data(), 20, 10, 0.5, 0.0, 0.0, 0.0};
  RaycastConfig cfg;
  GridRaycaster open(cfg);
  EXPECT_FALSE(
      open.cast(g, 1.25, 1.25, 0.0, 100.0).hit);  // through the unknown cell, out of the map
  cfg.unknown_blocks = true;
  GridRaycaster strict(cfg);
  EXPECT_NEAR(strict.cast(g, 1.25, 1.25, 0.0, 100.0).range, 7.5 - 1.25, 1e-12);
  cfg = RaycastConfig{};
  cfg.outside_blocks = true;
  GridRaycaster walled(cfg);
  const RayHit border = walled.cast(g, 1.25, 1.25, M_PI / 2, 100.0);  // up to y = 5
  EXPECT_TRUE(border.hit);
  EXPECT_NEAR(border.range, 5.0 - 1.25, 1e-12);
  EXPECT_EQ(border.col, -1);
}

TEST(GridRaycast, BadInputIsCountedNotFatal) {
  std::vector<std::int8_t> cells(4, 0);
  GridView g{cells.data(), 2, 2, 1.0, 0.0, 0.0, 0.0};
  GridRaycaster caster;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(caster.cast(g, nan, 0.0, 0.0, 1.0).valid);
  EXPECT_FALSE(caster.cast(g, 0.0, 0.0, std::numeric_limits<double>::infinity(), 1.0).valid);
  EXPECT_FALSE(caster.cast(g, 0.0, 0.0, 0.0, -1.0).valid);
  EXPECT_TRUE(std::isnan(caster.cast(g, 0.0, 0.0, 0.0, 0.0).range));
  GridView empty{};
  EXPECT_FALSE(caster.cast(empty, 0.0, 0.0, 0.0, 1.0).valid);
  EXPECT_EQ(caster.invalid_casts(), 5u);
  EXPECT_TRUE(caster.cast(g, 0.5, 0.5, 0.0, 1.0).valid);
  EXPECT_EQ(caster.invalid_casts(), 5u);
  // Finite but absurd input is valid and harmless: far away, nothing within range.
  const RayHit far = caster.cast(g, 1e300, -1e300, 2.0, 1e308);
  EXPECT_TRUE(far.valid);
  EXPECT_FALSE(far.hit);
  cells[0] = 100;
  const RayHit back = caster.cast(g, -1e6, 0.5, 0.0, 2e6);  // from far left, into cell (0, 0)
  EXPECT_TRUE(back.hit);
  EXPECT_NEAR(back.range, 1e6, 1e-6);
}

TEST(GridRaycast, ConfigValidationNamesTheField) {
  RaycastConfig cfg;
  EXPECT_EQ(cfg.validate(), "");
  cfg.occupied_threshold = 0;
  EXPECT_NE(cfg.validate().find("occupied_threshold"), std::string::npos);
  GridRaycaster caster(cfg);
  EXPECT_NE(caster.config_error().find("occupied_threshold"), std::string::npos);
  EXPECT_EQ(caster.config().occupied_threshold, 65);  // fell back to defaults
}

TEST(GridRaycast, ScanMatchesSingleCastsAndAllocatesNothing) {
  std::mt19937_64 rng(99);
  TestGrid g = random_grid(rng, 120, 90, 0.05, 0.02);
  GridRaycaster caster;
  std::vector<float> scan(361), single(361);
  const Eigen::Vector3d pose(g.view.origin_x + 1.0, g.view.origin_y + 1.0, 0.4);
  sextant::AllocationScope scope;
  int hits = 0;
  for (int rep = 0; rep < 50; ++rep)
    hits += caster.cast_scan(g.view, pose, -M_PI, M_PI / 180.0, 8.0, scan);
  for (int k = 0; k < 1000; ++k) (void)caster.cast(g.view, pose.x(), pose.y(), k * 0.01, 8.0);
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GT(hits, 0);
  for (std::size_t b = 0; b < scan.size(); ++b) {
    const RayHit h = caster.cast(g.view, pose.x(), pose.y(),
                                 pose.z() - M_PI + static_cast<double>(b) * M_PI / 180.0, 8.0);
    EXPECT_EQ(scan[b], static_cast<float>(h.range)) << b;
  }
}

}  // namespace
