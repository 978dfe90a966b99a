// The 2D grid against OctoMap's z = 0 slice built from the same Intel corrected beams
// (5 cm, 30 m max range, octomap_server sensor model).
//  - exact-DDA traversal: the same cells as OctoMap's computeRayKeys, so >= 99.9% of the cells
//    either marks as known agree (free / occupied / unknown);
//  - Bresenham traversal: 8-connected rays visit max(|dx|,|dy|) cells where OctoMap's 4-connected
//    rays visit |dx|+|dy|, so OctoMap knows more cells in the sparse far field between diverging
//    beams; where both know a cell they agree on free/occupied on >= 99%.
#include <gtest/gtest.h>
#include <octomap/octomap.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "../mapper_common/radish_beams.hpp"
#include "sextant/occupancy_grid/occupancy_grid.hpp"

namespace og = sextant::occupancy_grid;
namespace mt = sextant::mapper_test;

namespace {

struct Agreement {
  long both_free = 0, both_occ = 0, free_vs_occ = 0, occ_vs_free = 0;  // grid vs octomap
  long grid_only = 0, octo_only = 0;
  [[nodiscard]] long both_known() const { return both_free + both_occ + free_vs_occ + occ_vs_free; }
  [[nodiscard]] long known_either() const { return both_known() + grid_only + octo_only; }
  [[nodiscard]] double agreement() const {
    return static_cast<double>(both_free + both_occ) / static_cast<double>(known_either());
  }
  [[nodiscard]] double agreement_both_known() const {
    return static_cast<double>(both_free + both_occ) / static_cast<double>(both_known());
  }
};

const std::string& intel_path() {
  static const std::string p =
      std::string(SEXTANT_SHARED_DATA_DIR) + "/radish/intel-corrected.log.gz";
  return p;
}

// OctoMap built once for the suite.
// Intel's explored area is > 500 m^2 = 200k cells (a third of the log under the sanitizers).
#if defined(SEXTANT_SANITIZE)
constexpr long kMinKnown = 100000;
#else
constexpr long kMinKnown = 200000;
#endif

struct Shared {
  mt::RadishScans data;
  std::size_t scans_in_log = 0;
  std::unique_ptr<octomap::OcTree> tree;
};
const Shared& shared() {
  static const Shared s = [] {
    Shared out;
    out.data = mt::load_radish(intel_path());
    if (!out.data.error.empty()) return out;
    out.scans_in_log = out.data.scans.size();
#if defined(SEXTANT_SANITIZE)
    // Under ASan every OctoMap allocation goes through the sanitizer's allocator (~5 min for the
    // whole log on CI's loaded cores): the first third of the log checks memory safety as well.
    out.data.scans.resize(std::min<std::size_t>(out.data.scans.size(), 300));
#endif
    og::GridConfig cfg;
    out.tree = std::make_unique<octomap::OcTree>(cfg.resolution);
    mt::set_octomap_server_model(*out.tree);
    octomap::Pointcloud cloud;
    octomap::point3d origin;
    for (const auto& sc : out.data.scans) {
      mt::to_octomap_cloud(sc, cloud, origin);
      out.tree->insertPointCloud(cloud, origin, cfg.max_range);
    }
    return out;
  }();
  return s;
}

Agreement compare(const og::OccupancyGrid& g, const octomap::OcTree& tree) {
  Agreement a;
  // Only the cells inside the union of both maps' known bounding boxes can be known.
  double xmin, ymin, zmin, xmax, ymax, zmax;
  tree.getMetricMin(xmin, ymin, zmin);
  tree.getMetricMax(xmax, ymax, zmax);
  int c_lo = g.width(), r_lo = g.height(), c_hi = -1, r_hi = -1;
  for (int row = 0; row < g.height(); ++row)
    for (int col = 0; col < g.width(); ++col)
      if (g.observed(col, row)) {
        c_lo = std::min(c_lo, col);
        c_hi = std::max(c_hi, col);
        r_lo = std::min(r_lo, row);
        r_hi = std::max(r_hi, row);
      }
  int c, r;
  if (g.world_to_cell(xmin, ymin, c, r)) {
    c_lo = std::min(c_lo, c);
    r_lo = std::min(r_lo, r);
  }
  if (g.world_to_cell(xmax, ymax, c, r)) {
    c_hi = std::max(c_hi, c);
    r_hi = std::max(r_hi, r);
  }
  const double half = 0.5 * g.config().resolution;
  for (int row = std::max(r_lo - 1, 0); row <= std::min(r_hi + 1, g.height() - 1); ++row) {
    for (int col = std::max(c_lo - 1, 0); col <= std::min(c_hi + 1, g.width() - 1); ++col) {
      const og::CellState s = g.state(col, row);
      const octomap::OcTreeNode* n = tree.search(g.cell_center_x(col), g.cell_center_y(row), half);
      if (n == nullptr) {
        if (s != og::CellState::kUnknown) ++a.grid_only;
        continue;
      }
      const bool o = tree.isNodeOccupied(n);
      if (s == og::CellState::kUnknown)
        ++a.octo_only;
      else if (s == og::CellState::kFree)
        (o ? a.free_vs_occ : a.both_free)++;
      else
        (o ? a.both_occ : a.occ_vs_free)++;
    }
  }
  return a;
}

Agreement build_and_compare(og::RayTraversal traversal) {
  og::GridConfig cfg;  // 5 cm, origin (-50, -50), 2000 x 2000, octomap_server model, 30 m
  cfg.traversal = traversal;
  og::OccupancyGrid grid(cfg);
  std::uint64_t clipped = 0;
  for (const auto& s : shared().data.scans) {
    const og::InsertStats st = grid.insert_scan(mt::laser_pose(s), mt::scan_view(s));
    EXPECT_FALSE(st.rejected);
    clipped += st.beams_clipped;
  }
  EXPECT_EQ(clipped, 0u) << "the 100 m x 100 m grid should hold all of Intel at 30 m";
  const Agreement a = compare(grid, *shared().tree);
  std::printf(
      "%s: known by either %ld, agree %.5f (both known %ld, agree there %.5f): both free %ld,"
      " both occ %ld, grid free/octo occ %ld, grid occ/octo free %ld, grid only %ld,"
      " octomap only %ld\n",
      traversal == og::RayTraversal::kBresenham    ? "bresenham"
      : traversal == og::RayTraversal::kBresenham4 ? "bresenham4"
                                                   : "exact-dda",
      a.known_either(), a.agreement(), a.both_known(), a.agreement_both_known(), a.both_free,
      a.both_occ, a.free_vs_occ, a.occ_vs_free, a.grid_only, a.octo_only);
  return a;
}

}  // namespace

TEST(MapperGridVsOctomap, ExactDdaMatchesOctomapZ0Slice) {
  if (!std::filesystem::exists(intel_path())) GTEST_SKIP() << "missing " << intel_path();
  ASSERT_EQ(shared().data.error, "");
  ASSERT_EQ(shared().scans_in_log, 910u);
  const Agreement a = build_and_compare(og::RayTraversal::kExactDda);
  EXPECT_GT(a.known_either(), kMinKnown);
  EXPECT_GE(a.agreement(), 0.999);
}

TEST(MapperGridVsOctomap, BresenhamAgreesWhereBothKnow) {
  if (!std::filesystem::exists(intel_path())) GTEST_SKIP() << "missing " << intel_path();
  ASSERT_EQ(shared().data.error, "");
  const Agreement a = build_and_compare(og::RayTraversal::kBresenham);
  EXPECT_GE(a.agreement_both_known(), 0.99);
  // The 8- vs 4-connected difference: OctoMap knows strictly more of the far field.
  EXPECT_GT(a.octo_only, 4 * a.grid_only);
  EXPECT_GE(a.agreement(), 0.80);
  // The 4-connected integer Bresenham (in this test so that the OctoMap reference, ~1 min to
  // build under load, is built once) visits OctoMap's far-field cells too: the bar is >= 97% of
  // the cells either map knows. Measured 0.99999 (874,206 cells), as exact DDA: the remaining 9
  // cells show the same pattern with the double-precision exact traversal, so they come from
  // OctoMap's float32 point/origin coordinates, not from the traversal.
  const Agreement b4 = build_and_compare(og::RayTraversal::kBresenham4);
  EXPECT_GT(b4.known_either(), kMinKnown);
  EXPECT_GE(b4.agreement(), 0.99);
  EXPECT_GE(b4.agreement_both_known(), 0.999);
  EXPECT_EQ(og::GridConfig{}.traversal, og::RayTraversal::kBresenham4);  // the default: >= 0.97
}
