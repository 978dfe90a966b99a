// OccupancyGrid: log-odds against hand-computed cells, beam semantics, bad data, allocations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <span>
#include <utility>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/occupancy_grid/bresenham.hpp"
#include "sextant/occupancy_grid/occupancy_grid.hpp"

namespace og = sextant::occupancy_grid;

namespace {

// 1 m cells, origin (0, 0): cell (c, r) is [c, c+1) x [r, r+1), convenient for hand checks.
og::GridConfig unit_config(int w = 64, int h = 64) {
  og::GridConfig c;
  c.resolution = 1.0;
  c.origin_x = 0.0;
  c.origin_y = 0.0;
  c.width = w;
  c.height = h;
  c.max_range = 1000.0;
  return c;
}

// Raw int16 log-odds the grid should hold, from the textbook formula in double precision.
int raw(double log_odds) { return static_cast<int>(std::lround(log_odds * og::kLogOddsScale)); }
double logit(double p) { return std::log(p / (1.0 - p)); }

og::ScanView one_beam(const float* r, float angle) {
  og::ScanView s;
  s.ranges = std::span<const float>(r, 1);
  s.angle_min = angle;
  s.angle_increment = 0.0f;
  s.range_min = 0.0f;
  s.range_max = 1000.0f;
  return s;
}

}  // namespace

TEST(MapperGrid, ConfigValidateNamesField) {
  og::GridConfig c;
  EXPECT_EQ(c.validate(), "");
  c.resolution = 0.0;
  EXPECT_NE(c.validate().find("resolution"), std::string::npos);
  c = og::GridConfig{};
  c.prob_hit = 0.4;
  EXPECT_NE(c.validate().find("prob_hit"), std::string::npos);
  c = og::GridConfig{};
  c.clamp_max = 0.1;
  EXPECT_NE(c.validate().find("clamp_max"), std::string::npos);
  c = og::GridConfig{};
  c.width = -3;
  EXPECT_NE(c.validate().find("width"), std::string::npos);
  EXPECT_THROW(og::OccupancyGrid{c}, std::invalid_argument);
  for (int threads : {0, 5}) {
    c = og::GridConfig{};
    c.threads = threads;
    EXPECT_NE(c.validate().find("threads"), std::string::npos) << threads;
  }
  // A miss increment beyond the 16-bit update (logit(0.0002) = -8.5 from a prior of 0.5).
  c = og::GridConfig{};
  c.prob_miss = 0.0002;
  EXPECT_NE(c.validate().find("prob_miss"), std::string::npos);
  c.prob_miss = 0.0004;  // -7.8: accepted
  EXPECT_EQ(c.validate(), "");
}

TEST(MapperGrid, WorldToCellFloorConvention) {
  og::GridConfig c = unit_config(10, 5);
  c.origin_x = -2.0;
  c.origin_y = 3.0;
  c.resolution = 0.5;
  og::OccupancyGrid g(c);
  int col = -1, row = -1;
  ASSERT_TRUE(g.world_to_cell(-2.0, 3.0, col, row));
  EXPECT_EQ(col, 0);
  EXPECT_EQ(row, 0);
  ASSERT_TRUE(g.world_to_cell(-1.5, 3.49, col, row));
  EXPECT_EQ(col, 1);
  EXPECT_EQ(row, 0);
  EXPECT_FALSE(g.world_to_cell(-2.0001, 3.0, col, row));
  EXPECT_FALSE(g.world_to_cell(3.0, 3.0, col, row));  // x = origin + width*res: outside
  ASSERT_TRUE(g.world_to_cell(2.99, 5.49, col, row));
  EXPECT_EQ(col, 9);
  EXPECT_EQ(row, 4);
  EXPECT_DOUBLE_EQ(g.cell_center_x(0), -1.75);
  EXPECT_DOUBLE_EQ(g.cell_center_y(4), 5.25);
}

TEST(MapperGrid, LogOddsMatchHandComputedCells) {
  og::OccupancyGrid g(unit_config());
  // Sensor at centre of (10, 20), beam along +x of length 5: free (10..14, 20), hit (15, 20).
  const float r = 5.0f;
  const og::Pose2 pose{10.5, 20.5, 0.0};
  const double l_hit = logit(0.7), l_miss = logit(0.4);
  const double l_min = logit(0.12), l_max = logit(0.97);
  for (int k = 1; k <= 6; ++k) {
    const og::InsertStats st = g.insert_scan(pose, one_beam(&r, 0.0f));
    EXPECT_EQ(st.beams_hit, 1u);
    EXPECT_EQ(st.cells_traversed, 6u);
    for (int c = 10; c < 15; ++c) {
      // Increments are quantised once (raw(l)), then accumulated exactly in integers.
      EXPECT_EQ(g.raw_log_odds(c, 20), std::max(k * raw(l_miss), raw(l_min)))
          << "k=" << k << " c=" << c;
      EXPECT_NEAR(g.log_odds(c, 20), std::max(k * l_miss, l_min), 1e-3 * k);
      EXPECT_EQ(g.state(c, 20), og::CellState::kFree);
    }
    EXPECT_EQ(g.raw_log_odds(15, 20), std::min(k * raw(l_hit), raw(l_max))) << "k=" << k;
    EXPECT_NEAR(g.log_odds(15, 20), std::min(k * l_hit, l_max), 1e-3 * k);
    EXPECT_EQ(g.state(15, 20), og::CellState::kOccupied);
  }
  // Hand values: 0.7 -> 0.847298, 0.4 -> -0.405465, 0.12 -> -1.992430, 0.97 -> 3.476099.
  EXPECT_EQ(g.hit_increment(), 847);
  EXPECT_EQ(g.miss_increment(), -405);
  EXPECT_EQ(g.clamp_min_raw(), -1992);
  EXPECT_EQ(g.clamp_max_raw(), 3476);
  EXPECT_EQ(g.raw_log_odds(15, 20), 3476);   // 6 hits * 847 > 3476: clamped
  EXPECT_EQ(g.raw_log_odds(12, 20), -1992);  // 6 misses * -405 < -1992: clamped
  EXPECT_FALSE(g.observed(16, 20));
  EXPECT_FALSE(g.observed(10, 21));
  EXPECT_EQ(g.state(16, 20), og::CellState::kUnknown);
  std::vector<std::int8_t> occ(64 * 64);
  ASSERT_TRUE(g.export_occupancy(occ));
  EXPECT_EQ(occ[20 * 64 + 16], -1);
  EXPECT_EQ(occ[20 * 64 + 15], 97);
  EXPECT_EQ(occ[20 * 64 + 12], 12);
}

TEST(MapperGrid, NonHalfPriorUsesTextbookIncrement) {
  og::GridConfig c = unit_config();
  c.prior = 0.45;
  og::OccupancyGrid g(c);
  const float r = 3.0f;
  (void)g.insert_scan({5.5, 5.5, 0.0}, one_beam(&r, 0.0f));
  EXPECT_EQ(g.raw_log_odds(5, 5), raw(logit(0.45)) + raw(logit(0.4) - logit(0.45)));
  EXPECT_EQ(g.raw_log_odds(8, 5), raw(logit(0.45)) + raw(logit(0.7) - logit(0.45)));
  EXPECT_EQ(g.raw_log_odds(20, 20), raw(logit(0.45)));
  EXPECT_FALSE(g.observed(20, 20));
}

TEST(MapperGrid, EachCellUpdatedOncePerScanOccupiedWins) {
  og::OccupancyGrid g(unit_config());
  // Beam 0 along +x hits (13, 10); beam 1 along +x, longer, passes through (13, 10) to (16, 10);
  // beam 2 duplicates beam 0. OctoMap's insertPointCloud semantics: (13,10) gets one hit,
  // (10..12,10) one miss each, (14,15) one miss.
  const float ranges[3] = {3.0f, 6.0f, 3.0f};
  og::ScanView s;
  s.ranges = ranges;
  s.angle_min = 0.0f;
  s.angle_increment = 0.0f;
  s.range_max = 100.0f;
  const og::InsertStats st = g.insert_scan({10.5, 10.5, 0.0}, s);
  EXPECT_EQ(st.beams_hit, 3u);
  EXPECT_EQ(g.raw_log_odds(13, 10), 847);
  EXPECT_EQ(g.raw_log_odds(16, 10), 847);
  for (int c : {10, 11, 12, 14, 15}) EXPECT_EQ(g.raw_log_odds(c, 10), -405) << c;
  EXPECT_EQ(st.cells_updated, 7u);  // (10..16, 10)
  EXPECT_EQ(st.cells_traversed, 3u + 3u + 6u + 3u);
}

TEST(MapperGrid, MaxRangeMarksFreeWithoutEndpoint) {
  og::GridConfig c = unit_config();
  c.max_range = 8.0;
  og::OccupancyGrid g(c);
  // range_max 20: a 20 m reading is "no return": free up to min(max_range, range_max) = 8 m.
  // A 12 m reading is a return beyond max_range: free up to 8 m, no endpoint (as octomap).
  const float ranges[2] = {20.0f, 12.0f};
  og::ScanView s;
  s.ranges = ranges;
  s.angle_min = 0.0f;
  s.angle_increment = static_cast<float>(std::numbers::pi / 2);
  s.range_max = 20.0f;
  const og::InsertStats st = g.insert_scan({2.5, 2.5, 0.0}, s);
  EXPECT_EQ(st.beams_max_range, 2u);
  EXPECT_EQ(st.beams_hit, 0u);
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(g.state(2 + k, 2), og::CellState::kFree) << k;
    EXPECT_EQ(g.state(2, 2 + k), og::CellState::kFree) << k;
  }
  EXPECT_EQ(g.state(10, 2), og::CellState::kUnknown);
  EXPECT_EQ(g.state(2, 10), og::CellState::kUnknown);
  // Scan range_max smaller than the config's: free only up to the sensor's limit.
  og::OccupancyGrid g2(c);
  const float r2 = 5.0f;
  og::ScanView s2 = one_beam(&r2, 0.0f);
  s2.range_max = 5.0f;
  (void)g2.insert_scan({2.5, 2.5, 0.0}, s2);
  EXPECT_EQ(g2.state(6, 2), og::CellState::kFree);
  EXPECT_EQ(g2.state(7, 2), og::CellState::kUnknown);
}

TEST(MapperGrid, InvalidReadingsSkippedAndCounted) {
  og::GridConfig c = unit_config();
  c.min_range = 0.5;
  og::OccupancyGrid g(c);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const float ranges[6] = {nan, inf, -inf, -1.0f, 0.2f, 4.0f};
  og::ScanView s;
  s.ranges = ranges;
  s.angle_min = 0.0f;
  s.angle_increment = 0.0f;
  s.range_min = 0.0f;
  s.range_max = 0.0f;  // no stated sensor limit: +Inf is then not a max-range reading
  const og::InsertStats st = g.insert_scan({5.5, 5.5, 0.0}, s);
  EXPECT_FALSE(st.rejected);
  EXPECT_EQ(st.beams_invalid, 5u);
  EXPECT_EQ(st.beams_hit, 1u);
  EXPECT_EQ(g.totals().beams_invalid, 5u);
  EXPECT_EQ(g.state(9, 5), og::CellState::kOccupied);
  // laser_scan_t semantics: with range_max stated, +Inf is still invalid (not finite).
  s.range_max = 30.0f;
  s.range_min = 4.5f;  // the 4 m reading is now below range_min
  const og::InsertStats st2 = g.insert_scan({5.5, 5.5, 0.0}, s);
  EXPECT_EQ(st2.beams_invalid, 6u);
}

TEST(MapperGrid, BadPosesAndScansCountedWithoutTouchingTheMap) {
  og::GridConfig c = unit_config(32, 32);
  c.max_beams = 4;
  og::OccupancyGrid g(c);
  const float r = 3.0f;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(g.insert_scan({nan, 1.0, 0.0}, one_beam(&r, 0.0f)).rejected);
  EXPECT_TRUE(g.insert_scan({1.0, 1.0, std::numeric_limits<double>::infinity()}, one_beam(&r, 0.0f))
                  .rejected);
  EXPECT_TRUE(g.insert_scan({1e12, 1.0, 0.0}, one_beam(&r, 0.0f)).rejected);
  const float many[5] = {1, 1, 1, 1, 1};
  og::ScanView big = one_beam(many, 0.0f);
  big.ranges = many;
  EXPECT_TRUE(g.insert_scan({5.0, 5.0, 0.0}, big).rejected);
  og::ScanView bad_angle = one_beam(&r, std::numeric_limits<float>::quiet_NaN());
  EXPECT_TRUE(g.insert_scan({5.0, 5.0, 0.0}, bad_angle).rejected);
  EXPECT_EQ(g.totals().scans_rejected, 5u);
  // Empty scan: fine, nothing happens.
  og::ScanView empty;
  const og::InsertStats e = g.insert_scan({5.0, 5.0, 0.0}, empty);
  EXPECT_FALSE(e.rejected);
  EXPECT_EQ(e.cells_traversed, 0u);
  // Far outside: every valid beam clipped, nothing touched.
  const og::InsertStats far = g.insert_scan({5000.0, -7000.0, 0.3}, one_beam(&r, 0.0f));
  EXPECT_EQ(far.beams_clipped, 1u);
  EXPECT_EQ(far.cells_traversed, 0u);
  for (int row = 0; row < 32; ++row)
    for (int col = 0; col < 32; ++col) ASSERT_FALSE(g.observed(col, row));
}

TEST(MapperGrid, PartlyOutsideRaysClipped) {
  og::OccupancyGrid g(unit_config(16, 16));
  // Sensor outside on the left, beam crossing the whole map and ending outside on the right.
  const float r = 30.0f;
  og::InsertStats st = g.insert_scan({-5.5, 8.5, 0.0}, one_beam(&r, 0.0f));
  EXPECT_EQ(st.beams_clipped, 1u);
  EXPECT_EQ(st.endpoints_outside, 1u);
  EXPECT_EQ(st.cells_traversed, 16u);
  for (int c = 0; c < 16; ++c) EXPECT_EQ(g.state(c, 8), og::CellState::kFree);
  // Sensor inside, endpoint outside (diagonal): cells up to the border, no out-of-bounds write.
  const float r2 = 40.0f;
  st = g.insert_scan({2.5, 2.5, std::numbers::pi / 4}, one_beam(&r2, 0.0f));
  EXPECT_EQ(st.beams_clipped, 1u);
  EXPECT_EQ(g.state(15, 15), og::CellState::kFree);
  EXPECT_EQ(g.state(2, 2), og::CellState::kFree);
}

TEST(MapperGrid, SensorOffsetComposesWithRobotPose) {
  og::GridConfig c = unit_config();
  c.sensor_x = 2.0;  // 2 m ahead of the robot, turned left by 90 degrees
  c.sensor_yaw = std::numbers::pi / 2;
  og::OccupancyGrid g(c);
  const float r = 4.0f;
  // Robot at (10.5, 10.5) facing +y: sensor at (10.5, 12.5) facing -x; beam hits (6.5, 12.5).
  (void)g.insert_scan({10.5, 10.5, std::numbers::pi / 2}, one_beam(&r, 0.0f));
  EXPECT_EQ(g.state(6, 12), og::CellState::kOccupied);
  EXPECT_EQ(g.state(10, 12), og::CellState::kFree);
  EXPECT_EQ(g.state(7, 12), og::CellState::kFree);
  EXPECT_EQ(g.state(10, 10), og::CellState::kUnknown);
}

namespace {
// Single-beam scans on seeded random rays: the grid must mark exactly the oracle's cells free
// and the end cell occupied, for the traversal under test.
void expect_random_beams_match_oracle(og::RayTraversal traversal, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> cell(0, 99);
  og::GridConfig c = unit_config(100, 100);
  c.traversal = traversal;
  og::OccupancyGrid g(c);
  for (int trial = 0; trial < 300; ++trial) {
    g.clear();
    const int c0 = cell(rng), r0 = cell(rng), c1 = cell(rng), r1 = cell(rng);
    const double dx = c1 - c0, dy = r1 - r0;
    const float r = static_cast<float>(std::hypot(dx, dy));
    const float a = static_cast<float>(std::atan2(dy, dx));
    (void)g.insert_scan({c0 + 0.5, r0 + 0.5, 0.0}, one_beam(&r, a));
    std::set<std::pair<int, int>> expect_free;
    const auto add = [&](int x, int y) { expect_free.emplace(x, y); };
    if (traversal == og::RayTraversal::kBresenham) {
      og::bresenham_visit(c0, r0, c1, r1, add);
    } else {
      // The end point as insert_scan computes it (1 m cells, origin 0): sensor + r (cos a, sin a).
      const double ad = static_cast<double>(a);
      og::bresenham4_visit(c0 + 0.5, r0 + 0.5, c0 + 0.5 + r * std::cos(ad),
                           r0 + 0.5 + r * std::sin(ad), add);
    }
    for (int y = 0; y < 100; ++y)
      for (int x = 0; x < 100; ++x) {
        og::CellState want = og::CellState::kUnknown;
        if (x == c1 && y == r1)
          want = og::CellState::kOccupied;
        else if (expect_free.count({x, y}))
          want = og::CellState::kFree;
        ASSERT_EQ(g.state(x, y), want) << "trial " << trial << " cell " << x << "," << y << " ray "
                                       << c0 << "," << r0 << " -> " << c1 << "," << r1;
      }
  }
}
}  // namespace

TEST(MapperGrid, RandomBeamsMatchOracleCells) {
  expect_random_beams_match_oracle(og::RayTraversal::kBresenham, 42);
}

// The default traversal (4-connected integer Bresenham) against bresenham4_visit, itself checked
// against an exact border-crossing oracle in test_bresenham4.cpp.
TEST(MapperGrid, RandomBeamsMatchOracleCellsBresenham4) {
  EXPECT_EQ(og::GridConfig{}.traversal, og::RayTraversal::kBresenham4);
  expect_random_beams_match_oracle(og::RayTraversal::kBresenham4, 43);
}

// insert_scan caches cos / sin of the beams' sensor-frame angles per scan geometry: a scan whose
// angle_min, angle_increment or beam count differs from the last one must not reuse stale
// directions. Each scan of the sequence, inserted after the others into one grid (cleared in
// between), must leave exactly the cells a fresh grid fed that scan alone has.
TEST(MapperGrid, BeamDirectionCacheFollowsScanGeometry) {
  const std::vector<float> ranges = {20.0f, 25.0f, 18.5f, 30.0f, 22.0f, 27.5f, 19.0f, 24.0f};
  struct Geometry {
    std::size_t beams;
    float angle_min, angle_increment;
  };
  const Geometry seq[] = {{5, -1.0f, 0.3f},  {3, -1.0f, 0.3f},  {5, -1.0f, 0.35f},
                          {8, -1.0f, 0.35f}, {8, -0.4f, 0.35f}, {8, -0.4f, -0.35f},
                          {2, -0.4f, -0.35f}};
  og::OccupancyGrid reused(unit_config());
  for (const Geometry& g : seq) {
    og::ScanView s;
    s.ranges = std::span<const float>(ranges.data(), g.beams);
    s.angle_min = g.angle_min;
    s.angle_increment = g.angle_increment;
    reused.clear();
    (void)reused.insert_scan({32.2, 31.7, 0.4}, s);
    og::OccupancyGrid fresh(unit_config());
    (void)fresh.insert_scan({32.2, 31.7, 0.4}, s);
    int known = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        ASSERT_EQ(reused.raw_log_odds(x, y), fresh.raw_log_odds(x, y))
            << x << "," << y << " beams " << g.beams;
        ASSERT_EQ(reused.observed(x, y), fresh.observed(x, y));
        known += fresh.observed(x, y) ? 1 : 0;
      }
    EXPECT_GT(known, static_cast<int>(15 * g.beams));  // the beams were traced
  }
}

TEST(MapperGrid, StampWrapKeepsOncePerScanAndObservedCells) {
  og::OccupancyGrid g(unit_config(16, 16));
  const float r = 3.0f;
  (void)g.insert_scan({1.5, 1.5, 0.0}, one_beam(&r, 0.0f));
  og::ScanView empty;
  for (int i = 0; i < 70000; ++i) (void)g.insert_scan({1.5, 1.5, 0.0}, empty);
  EXPECT_TRUE(g.observed(2, 1));
  EXPECT_EQ(g.raw_log_odds(2, 1), -405);
  const float two[2] = {3.0f, 3.0f};
  og::ScanView s = one_beam(two, 0.0f);
  s.ranges = two;
  (void)g.insert_scan({1.5, 1.5, 0.0}, s);
  EXPECT_EQ(g.raw_log_odds(2, 1), -810);
  EXPECT_EQ(g.raw_log_odds(4, 1), 2 * 847);
}

// The reset on stamp wrap-around clears only the cells scans could have stamped. A scan at
// stamp 1, then 254 scans with no valid beam, then the same scan again at stamp 1 after the
// reset: every cell of that scan must get its second update, as in a grid fed the scan twice in
// a row. Two scans: beams all round (the box's edges are end cells) and a half plane (the
// sensor's column is the box's edge); one and two threads.
TEST(MapperGrid, StampResetCoversEveryStampedCell) {
  std::vector<float> ranges(181);
  for (std::size_t i = 0; i < ranges.size(); ++i) ranges[i] = 9.0f + static_cast<float>(i % 7);
  for (const float increment : {0.0349f, 0.0161f}) {  // 2 pi around; +-1.45 rad ahead
    for (const int threads : {1, 2}) {
      og::GridConfig c = unit_config(64, 64);
      c.threads = threads;
      og::OccupancyGrid wrapped(c), fresh(c);
      og::ScanView s;
      s.ranges = ranges;
      s.angle_min = increment > 0.03f ? -3.14159f : -1.45f;
      s.angle_increment = increment;
      s.range_max = 1000.0f;
      const og::Pose2 pose{30.3, 31.7, increment > 0.03f ? 0.1 : 0.0};
      (void)wrapped.insert_scan(pose, s);
      (void)fresh.insert_scan(pose, s);
      const std::vector<float> invalid(8, -1.0f);
      og::ScanView none = s;
      none.ranges = invalid;
      for (int i = 0; i < 254; ++i) (void)wrapped.insert_scan(pose, none);
      const std::uint64_t second = wrapped.insert_scan(pose, s).cells_updated;
      EXPECT_EQ(second, fresh.insert_scan(pose, s).cells_updated);
      int known = 0;
      for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
          ASSERT_EQ(wrapped.raw_log_odds(x, y), fresh.raw_log_odds(x, y))
              << "cell " << x << "," << y << " threads " << threads << " increment " << increment;
          known += fresh.observed(x, y) ? 1 : 0;
        }
      EXPECT_GT(known, 150);
    }
  }
}

TEST(MapperGrid, ZeroAllocationsPerScan) {
  og::GridConfig c;  // defaults: 2000 x 2000 at 5 cm
  og::OccupancyGrid g(c);
  std::vector<float> ranges(361);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> range(0.0f, 40.0f);
  og::ScanView s;
  s.angle_min = static_cast<float>(-std::numbers::pi / 2);
  s.angle_increment = static_cast<float>(std::numbers::pi / 360);
  s.range_max = 35.0f;
  (void)g.insert_scan({0.0, 0.0, 0.0}, s);  // warm-up
  sextant::AllocationScope scope;
  std::uint64_t traversed = 0;
  for (int k = 0; k < 200; ++k) {
    for (float& r : ranges) r = range(rng);
    ranges[k % 361] = std::numeric_limits<float>::quiet_NaN();
    s.ranges = ranges;
    traversed += g.insert_scan({0.1 * k - 10.0, 0.05 * k, 0.03 * k}, s).cells_traversed;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(scope.process_count(), 0u);  // the helper thread (threads = 2) too
  EXPECT_GT(traversed, 200u * 361u * 100u);
}

namespace {
// Seeded random scans for the thread-count comparison: sensors anywhere in and around a
// 120 x 90 map of 1 m cells (some outside it), beams of random length in random directions
// (some leave the map, some are no-return, some invalid; up to 357 beams, so the cut planning
// samples beams), every eighth scan with beams along the axes (angle increment pi / 2), which
// run on the sensor's row and column, and a few scans whose beams end in the sensor's cell or
// whose sampled beams are all invalid (nothing to balance on).
struct RandomScan {
  og::Pose2 pose;
  std::vector<float> ranges;
  og::ScanView view() const {
    og::ScanView s;
    s.ranges = ranges;
    s.angle_min = angle_min;
    s.angle_increment = angle_increment;
    s.range_max = 60.0f;
    return s;
  }
  float angle_min = 0.0f;
  float angle_increment = 0.0f;
};
std::vector<RandomScan> random_scans(std::uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> px(-10.0, 130.0), py(-10.0, 100.0), th(-3.2, 3.2);
  std::uniform_real_distribution<float> range(0.0f, 70.0f), ang(-3.2f, 3.2f), inc(0.0f, 0.1f);
  std::vector<RandomScan> out(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    RandomScan& s = out[static_cast<std::size_t>(k)];
    s.pose = {px(rng), py(rng), th(rng)};
    if (k % 3 == 0)
      s.pose = {std::floor(s.pose.x) + 0.5, std::floor(s.pose.y), 0.0};  // on a border
    s.ranges.resize(1 +
                    static_cast<std::size_t>(k % 90) * (k % 5 == 1 ? 4 : 1));  // up to 357 beams
    for (float& r : s.ranges) r = range(rng);
    s.ranges[0] = std::numeric_limits<float>::quiet_NaN();
    s.angle_min = ang(rng);
    s.angle_increment = inc(rng);
    if (k % 8 == 0) {
      s.pose.theta = 0.0;
      s.angle_min = 0.0f;
      s.angle_increment = static_cast<float>(std::numbers::pi / 2);
    }
    if (k % 37 == 5) {  // inside the map, every beam ends in the sensor's cell
      s.pose = {60.5, 45.5, 0.0};
      for (float& r : s.ranges) r = 0.3f;
    }
    if (k % 37 == 6) {  // every even beam (the sampled ones) invalid
      for (std::size_t i = 0; i < s.ranges.size(); i += 2) s.ranges[i] = -1.0f;
    }
  }
  return out;
}
}  // namespace

// The multi-threaded pass (row-major cell ranges, closed-form run entry, serial clipped beams)
// must leave exactly the map and the statistics of one thread, scan by scan, in both update
// modes and for every thread count.
TEST(MapperGrid, ThreadCountDoesNotChangeTheMap) {
  const std::vector<RandomScan> scans = random_scans(17, 400);
  for (const bool once : {true, false}) {
    og::GridConfig c = unit_config(120, 90);
    c.max_range = 55.0;
    c.no_return_free_range = 40.0;
    c.update_once_per_scan = once;
    c.threads = 1;
    og::OccupancyGrid one(c);
    for (int threads = 2; threads <= 4; ++threads) {
      c.threads = threads;
      og::OccupancyGrid many(c);
      one.clear();
      std::uint64_t traversed = 0, clipped = 0;
      for (std::size_t k = 0; k < scans.size(); ++k) {
        const og::InsertStats a = one.insert_scan(scans[k].pose, scans[k].view());
        const og::InsertStats b = many.insert_scan(scans[k].pose, scans[k].view());
        ASSERT_EQ(a.cells_traversed, b.cells_traversed) << "scan " << k << " threads " << threads;
        ASSERT_EQ(a.cells_updated, b.cells_updated) << "scan " << k << " threads " << threads;
        ASSERT_EQ(a.beams_clipped, b.beams_clipped) << "scan " << k;
        ASSERT_EQ(a.beams_hit, b.beams_hit) << "scan " << k;
        ASSERT_EQ(a.beams_invalid, b.beams_invalid) << "scan " << k;
        traversed += a.cells_traversed;
        clipped += a.beams_clipped;
        if (k % 50 != 49) continue;
        for (int y = 0; y < 90; ++y)
          for (int x = 0; x < 120; ++x) {
            ASSERT_EQ(one.raw_log_odds(x, y), many.raw_log_odds(x, y))
                << "cell " << x << "," << y << " after scan " << k << " threads " << threads
                << " once " << once;
            ASSERT_EQ(one.observed(x, y), many.observed(x, y));
          }
      }
      EXPECT_GT(traversed, 400u * 40u * 20u);  // the scans were traced...
      EXPECT_GT(clipped, 1000u);               // ... and many beams left the map
    }
  }
}

TEST(MapperGrid, EveryVisitModeUpdatesEachVisit) {
  og::GridConfig c = unit_config();
  c.update_once_per_scan = false;
  og::OccupancyGrid g(c);
  // Two identical beams: shared free cells get two misses, the endpoint two hits.
  const float two[2] = {3.0f, 3.0f};
  og::ScanView s = one_beam(two, 0.0f);
  s.ranges = two;
  const og::InsertStats st = g.insert_scan({10.5, 10.5, 0.0}, s);
  EXPECT_EQ(st.cells_traversed, 8u);
  EXPECT_EQ(st.cells_updated, 8u);
  for (int col : {10, 11, 12}) EXPECT_EQ(g.raw_log_odds(col, 10), -810) << col;
  EXPECT_EQ(g.raw_log_odds(13, 10), 2 * 847);
  // And the next scan keeps adding (no stale "touched" state).
  (void)g.insert_scan({10.5, 10.5, 0.0}, s);
  EXPECT_EQ(g.raw_log_odds(11, 10), -1620);
  EXPECT_EQ(g.raw_log_odds(13, 10), 4 * 847);
  (void)g.insert_scan({10.5, 10.5, 0.0}, s);
  EXPECT_EQ(g.raw_log_odds(13, 10), 3476);   // 6 hits clamped at logit(0.97)
  EXPECT_EQ(g.raw_log_odds(11, 10), -1992);  // 6 misses clamped at logit(0.12)
}

TEST(MapperGrid, NoReturnFreeRangeLimitsOrIgnoresNoReturnBeams) {
  og::GridConfig c = unit_config();
  c.max_range = 20.0;
  c.no_return_free_range = 4.0;
  og::OccupancyGrid g(c);
  const float r = 50.0f;  // >= range_max below: no return
  og::ScanView s = one_beam(&r, 0.0f);
  s.range_max = 40.0f;
  (void)g.insert_scan({2.5, 2.5, 0.0}, s);
  EXPECT_EQ(g.state(5, 2), og::CellState::kFree);  // 2.5 .. 6.5: cells 2..5
  EXPECT_EQ(g.state(6, 2), og::CellState::kUnknown);
  c.no_return_free_range = 0.0;
  og::OccupancyGrid g2(c);
  const og::InsertStats st = g2.insert_scan({2.5, 2.5, 0.0}, s);
  EXPECT_EQ(st.beams_max_range, 1u);
  EXPECT_EQ(st.cells_traversed, 0u);
  // A real return beyond max_range is unaffected by no_return_free_range: free up to 20 m.
  const float far = 30.0f;
  og::ScanView s2 = one_beam(&far, 0.0f);
  s2.range_max = 40.0f;
  (void)g2.insert_scan({2.5, 2.5, 0.0}, s2);
  EXPECT_EQ(g2.state(21, 2), og::CellState::kFree);
  EXPECT_EQ(g2.state(23, 2), og::CellState::kUnknown);
}

// Many-beam scans against a brute-force oracle of insertPointCloud's per-scan semantics: the
// free set is the union of every beam's bresenham4_visit cells minus the scan's end cells, the
// end cells of returns get one hit, the rest one miss, each clamped (eq. 9.7). 600 scans, so the
// 1-byte scan stamp wraps around twice; beams overlap near the sensor and repeat (same angle).
TEST(MapperGrid, ManyBeamScansMatchOncePerScanOracle) {
  og::OccupancyGrid g(unit_config(100, 100));  // default traversal: 4-connected, once per scan
  ASSERT_EQ(g.config().traversal, og::RayTraversal::kBresenham4);
  std::vector<int> want(100 * 100, 0);  // raw log-odds
  std::vector<bool> seen(100 * 100, false);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> pos(25.0, 75.0);
  std::uniform_real_distribution<float> range(0.0f, 24.0f), ang(-3.2f, 3.2f), inc(0.0f, 0.08f);
  std::uint64_t updated_oracle = 0, updated_grid = 0;
  for (int scan = 0; scan < 600; ++scan) {
    const double sx = pos(rng), sy = pos(rng);
    float ranges[24];
    for (float& r : ranges) r = range(rng);
    ranges[scan % 24] = 30.0f;  // >= range_max: no return, free up to range_max (25 m)
    og::ScanView s;
    s.ranges = ranges;
    s.angle_min = ang(rng);
    s.angle_increment = scan % 5 == 0 ? 0.0f : inc(rng);  // every fifth scan: all beams alike
    s.range_max = 25.0f;
    updated_grid += g.insert_scan({sx, sy, 0.0}, s).cells_updated;
    // Oracle, end points computed as insert_scan does (1 m cells at origin 0).
    std::set<int> hits, free_cells;
    for (int i = 0; i < 24; ++i) {
      const double a = 0.0 + s.angle_min + static_cast<double>(i) * s.angle_increment;
      const bool hit = ranges[i] < s.range_max;
      const double len = hit ? static_cast<double>(ranges[i]) : 25.0;
      const double u1 = (sx + len * std::cos(a) - 0.0) / 1.0,
                   v1 = (sy + len * std::sin(a) - 0.0) / 1.0;
      if (hit)
        hits.insert(static_cast<int>(std::floor(v1)) * 100 + static_cast<int>(std::floor(u1)));
      og::bresenham4_visit(sx, sy, u1, v1, [&](int x, int y) { free_cells.insert(y * 100 + x); });
    }
    for (int c : hits) {
      want[c] = std::min(want[c] + 847, 3476);
      seen[c] = true;
    }
    for (int c : free_cells) {
      if (hits.count(c)) continue;
      want[c] = std::max(want[c] - 405, -1992);
      seen[c] = true;
    }
    updated_oracle += hits.size();
    for (int c : free_cells) updated_oracle += hits.count(c) ? 0u : 1u;
    if (scan % 100 == 99 || scan < 3) {
      for (int c = 0; c < 100 * 100; ++c) {
        ASSERT_EQ(g.observed(c % 100, c / 100), seen[c])
            << "scan " << scan << " cell " << c % 100 << "," << c / 100;
        ASSERT_EQ(g.raw_log_odds(c % 100, c / 100), want[c])
            << "scan " << scan << " cell " << c % 100 << "," << c / 100;
      }
    }
  }
  EXPECT_EQ(updated_grid, updated_oracle);
}
