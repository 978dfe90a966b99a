// The default GridConfig on the real Intel corrected log (910 scans, 5 cm, 30 m) against the
// exact floating-point traversal, which tests/mapper_octomap shows equal to OctoMap's z = 0 slice
// (0.99999 of the cells either map knows). Cheap stand-in, without OctoMap, for the
// ">= 97% agreement with OctoMap" the default grid must keep: the default must keep the
// 4-connected, once-per-scan semantics (8-connected Bresenham, for contrast, misses far-field
// cells).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sextant/datasets/carmen_reader.hpp>
#include <string>
#include <vector>

#include "sextant/occupancy_grid/occupancy_grid.hpp"

namespace og = sextant::occupancy_grid;
namespace ds = sextant::datasets;

namespace {

const std::string& intel_path() {
  static const std::string p =
      std::string(SEXTANT_SHARED_DATA_DIR) + "/radish/intel-corrected.log.gz";
  return p;
}

struct Counts {
  long agree = 0, known_either = 0;
  [[nodiscard]] double agreement() const {
    return static_cast<double>(agree) / static_cast<double>(known_either);
  }
};

// Cells either grid knows, and of those the ones both put in the same state.
Counts compare(const og::OccupancyGrid& a, const og::OccupancyGrid& b) {
  Counts c;
  for (int row = 0; row < a.height(); ++row)
    for (int col = 0; col < a.width(); ++col) {
      const og::CellState sa = a.state(col, row), sb = b.state(col, row);
      if (sa == og::CellState::kUnknown && sb == og::CellState::kUnknown) continue;
      ++c.known_either;
      c.agree += sa == sb;
    }
  return c;
}

void insert_all(og::OccupancyGrid& g, const std::vector<ds::LaserScanRecord>& scans) {
  for (const auto& s : scans) {
    og::ScanView v;
    v.ranges = s.ranges;
    v.angle_min = static_cast<float>(s.angle_min);
    v.angle_increment = static_cast<float>(s.angle_increment);
    v.range_max = static_cast<float>(s.max_range);
    const og::InsertStats st =
        g.insert_scan({s.laser_pose.x, s.laser_pose.y, s.laser_pose.theta}, v);
    ASSERT_FALSE(st.rejected);
    ASSERT_EQ(st.beams_clipped, 0u);
    ASSERT_LE(st.cells_updated, st.cells_traversed);
  }
}

}  // namespace

TEST(MapperDefaultTraversal, IntelDefaultAgreesWithExactTraversal) {
  if (!std::filesystem::exists(intel_path())) GTEST_SKIP() << "missing " << intel_path();
  ds::CarmenLog log;
  ASSERT_EQ(ds::read_carmen_log(intel_path(), log, ds::ReadPolicy::kLenient), "");
  ASSERT_EQ(log.front_scans.size(), 910u);
#if defined(SEXTANT_SANITIZE)
  log.front_scans.resize(300);  // a third of the log keeps the sanitizer run short
#endif
  const og::GridConfig def;  // 2000 x 2000 at 5 cm around the origin, 30 m
  ASSERT_TRUE(def.update_once_per_scan);
  og::OccupancyGrid grid(def);
  insert_all(grid, log.front_scans);
  og::GridConfig exact_cfg = def;
  exact_cfg.traversal = og::RayTraversal::kExactDda;
  og::OccupancyGrid exact(exact_cfg);
  insert_all(exact, log.front_scans);
  og::GridConfig b8_cfg = def;
  b8_cfg.traversal = og::RayTraversal::kBresenham;
  og::OccupancyGrid b8(b8_cfg);
  insert_all(b8, log.front_scans);

  const Counts d = compare(grid, exact), e = compare(b8, exact);
  std::printf("default vs exact traversal: %.5f of %ld cells; 8-connected vs exact: %.5f of %ld\n",
              d.agreement(), d.known_either, e.agreement(), e.known_either);
  EXPECT_GT(d.known_either, 100000);  // Intel's explored area is > 250 m^2
  EXPECT_GE(d.agreement(), 0.995);
  EXPECT_LT(e.agreement(), 0.95);  // what the default avoids
  // Beams overlap near the sensor: once per scan, the repeated visits were not updates.
  EXPECT_GT(grid.totals().cells_traversed,
            grid.totals().cells_updated + grid.totals().cells_updated / 4);
}

// The default grid (two threads) against the same grid on one thread, on the real log: every
// cell's log-odds and the totals must be equal (the threads split each scan's cells by range).
TEST(MapperDefaultTraversal, IntelTwoThreadsEqualOneThread) {
  if (!std::filesystem::exists(intel_path())) GTEST_SKIP() << "missing " << intel_path();
  ds::CarmenLog log;
  ASSERT_EQ(ds::read_carmen_log(intel_path(), log, ds::ReadPolicy::kLenient), "");
#if defined(SEXTANT_SANITIZE)
  log.front_scans.resize(300);
#endif
  og::GridConfig two_cfg;
  two_cfg.threads = 2;
  og::GridConfig one_cfg = two_cfg;
  one_cfg.threads = 1;
  const og::GridConfig& def = one_cfg;
  og::OccupancyGrid two(two_cfg), one(one_cfg);
  insert_all(two, log.front_scans);
  insert_all(one, log.front_scans);
  EXPECT_EQ(two.totals().cells_traversed, one.totals().cells_traversed);
  EXPECT_EQ(two.totals().cells_updated, one.totals().cells_updated);
  EXPECT_GT(one.totals().cells_updated, 1000000u);
  long differ = 0, known = 0;
  for (int row = 0; row < def.height; ++row)
    for (int col = 0; col < def.width; ++col) {
      differ += two.raw_log_odds(col, row) != one.raw_log_odds(col, row) ||
                two.observed(col, row) != one.observed(col, row);
      known += one.observed(col, row);
    }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(known, 100000);
}
