// The map tools: grid / tree comparison against hand-counted cases, the CLIs end to end on a
// small synthetic CARMEN log (exit codes, outputs).
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sextant/io/ros_map.hpp>
#include <string>

#include "sextant/map_tools/grid_compare.hpp"
#include "sextant/map_tools/octree_compare.hpp"
#include "sextant/map_tools/tum_trajectory.hpp"

namespace mio = sextant::map_io;
namespace mtl = sextant::map_tools;

namespace {
const std::string kOut = SEXTANT_TEST_OUTPUT_DIR;
const std::string kBin = std::string(SEXTANT_BINARY_DIR) + "/tools/map_tools/";

mio::GridMap small_map() {
  mio::GridMap m;
  m.resolution = 0.5;
  m.origin_x = -1.0;
  m.origin_y = 2.0;
  m.resize(4, 3);  // all unknown
  m.at(0, 0) = 0;
  m.at(1, 0) = 0;
  m.at(2, 0) = 100;
  m.at(3, 2) = 70;
  return m;
}

// ctest runs each test in its own process, two at a time: one output file per test.
std::string output_path() {
  return kOut + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".cmd.out";
}
int run(const std::string& cmd) {
  return std::system((cmd + " > " + output_path() + " 2>&1").c_str());
}
std::string last_output() {
  std::ifstream in(output_path());
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
}  // namespace

TEST(MapperTools, GridCompareCountsByWorldPosition) {
  const mio::GridMap a = small_map();
  mio::GridMap b = small_map();
  b.at(0, 0) = 100;  // free -> occupied
  b.at(1, 0) = -1;   // known -> unknown
  b.at(0, 2) = 10;   // unknown -> free
  mtl::GridComparison c;
  ASSERT_EQ(mtl::compare_grids(a, b, c), "");
  EXPECT_EQ(c.a_free_b_occupied, 1u);
  EXPECT_EQ(c.only_a, 1u);
  EXPECT_EQ(c.only_b, 1u);
  EXPECT_EQ(c.both_occupied, 2u);  // (2,0) and (3,2)
  EXPECT_EQ(c.known_either(), 5u);
  EXPECT_DOUBLE_EQ(c.agreement(), 2.0 / 5.0);
  // Shifted origin by one cell: cells matched by world position.
  mio::GridMap s;
  s.resolution = 0.5;
  s.origin_x = -1.5;
  s.origin_y = 2.0;
  s.resize(5, 3);
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 4; ++col) s.at(col + 1, r) = a.at(col, r);
  ASSERT_EQ(mtl::compare_grids(a, s, c), "");
  EXPECT_EQ(c.known_either(), 4u);
  EXPECT_DOUBLE_EQ(c.agreement(), 1.0);
}

TEST(MapperTools, OctreeCompareIsLeafByLeafAcrossPruning) {
  octomap::OcTree a(0.1), b(0.1);
  // 8 sibling voxels all occupied: pruned into one node in a, kept expanded in b (lazy).
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) {
        (void)a.updateNode(0.05 + 0.1 * i, 0.05 + 0.1 * j, 0.05 + 0.1 * k, true);
        (void)b.updateNode(0.05 + 0.1 * i, 0.05 + 0.1 * j, 0.05 + 0.1 * k, true, true);
      }
  b.updateInnerOccupancy();
  EXPECT_LT(a.size(), b.size());
  mtl::OctreeComparison c = mtl::compare_octrees(a, b);
  EXPECT_TRUE(c.identical());
  EXPECT_EQ(c.both_occupied, 8u);
  (void)b.updateNode(1.05, 0.05, 0.05, false);
  c = mtl::compare_octrees(a, b);
  EXPECT_EQ(c.only_b, 1u);
  EXPECT_FALSE(c.identical());
  EXPECT_DOUBLE_EQ(c.agreement(), 8.0 / 9.0);
}

TEST(MapperTools, TumRoundTripAndErrors) {
  std::filesystem::create_directories(kOut);
  std::vector<mtl::TumPose> p(2);
  p[1].x = 1.5;
  p[1].qz = std::sin(0.25);
  p[1].qw = std::cos(0.25);
  ASSERT_EQ(mtl::write_tum(kOut + "/t.tum", p), "");
  std::vector<mtl::TumPose> q;
  ASSERT_EQ(mtl::read_tum(kOut + "/t.tum", q), "");
  ASSERT_EQ(q.size(), 2u);
  EXPECT_DOUBLE_EQ(q[1].x, 1.5);
  std::ofstream(kOut + "/bad.tum") << "# c\n1 2 3\n";
  EXPECT_NE(mtl::read_tum(kOut + "/bad.tum", q).find("bad.tum:2"), std::string::npos);
}

TEST(MapperTools, ClisEndToEndOnSyntheticCarmenLog) {
  if (!std::filesystem::exists(kBin + "sextant-map-from-carmen"))
    GTEST_SKIP() << "missing tools in " << kBin;
  std::filesystem::create_directories(kOut);
  // A robot in a 6 m x 4 m box room, 180 beams over 180 deg, exact analytic ranges.
  const std::string log = kOut + "/room.log";
  {
    std::ofstream f(log);
    for (int k = 0; k < 20; ++k) {
      const double x = 1.0 + 0.2 * k, y = 2.0, th = 0.3 * k;
      f << "FLASER 180";
      for (int i = 0; i < 180; ++i) {
        const double a = th - std::numbers::pi / 2 + i * std::numbers::pi / 180;
        const double dx = std::cos(a), dy = std::sin(a);
        double t = 1e9;
        if (dx > 1e-9) t = std::min(t, (6.0 - x) / dx);
        if (dx < -1e-9) t = std::min(t, (0.0 - x) / dx);
        if (dy > 1e-9) t = std::min(t, (4.0 - y) / dy);
        if (dy < -1e-9) t = std::min(t, (0.0 - y) / dy);
        f << " " << t;
      }
      f << " " << x << " " << y << " " << th << " " << x << " " << y << " " << th << " " << k * 0.1
        << " nohost " << k * 0.1 << "\n";
    }
  }
  const std::string yaml = kOut + "/room.yaml";
  ASSERT_EQ(
      run(kBin + "sextant-map-from-carmen --log " + log + " --out " + yaml + " --resolution 0.1"),
      0)
      << last_output();
  mio::GridMap m;
  ASSERT_EQ(mio::read_ros_map(yaml, m), "");
  // Walls occupied, interior free: check a few world positions.
  auto cell = [&](double x, double y) {
    return m.at(static_cast<int>(std::floor((x - m.origin_x) / m.resolution)),
                static_cast<int>(std::floor((y - m.origin_y) / m.resolution)));
  };
  EXPECT_EQ(cell(3.0, 2.0), 0);
  EXPECT_EQ(cell(1.55, 1.05), 0);
  EXPECT_EQ(cell(3.05, 0.05), 100);  // bottom wall y = 0 lies in the row [0, 0.1)
  EXPECT_EQ(cell(6.05, 2.05), 100);  // right wall x = 6 lies in column [6, 6.1)
  EXPECT_EQ(cell(8.0, 2.0), -1);     // outside: never seen
  EXPECT_TRUE(std::filesystem::exists(kOut + "/room.png"));
  EXPECT_TRUE(std::filesystem::exists(kOut + "/room.tum"));

  // Render with the trajectory; compare with itself (1.0) and with a damaged copy (< 1).
  ASSERT_EQ(run(kBin + "sextant-map-render --map " + yaml + " --trajectory " + kOut +
                "/room.tum --out " + kOut + "/r.png --scale 2"),
            0)
      << last_output();
  EXPECT_NE(last_output().find("20 trajectory poses (0 outside"), std::string::npos)
      << last_output();
  {
    // Default crop: every known cell but the outermost 0.1 % per side, the trajectory, plus
    // 1 m; --full: the whole canvas. Without the legend and scale bar (drawn in the corners of
    // each picture) the crop is exactly a window of the full picture.
    ASSERT_EQ(run(kBin + "sextant-map-render --map " + yaml + " --trajectory " + kOut +
                  "/room.tum --out " + kOut + "/a.png"),
              0)
        << last_output();
    ASSERT_EQ(run(kBin + "sextant-map-render --map " + yaml + " --trajectory " + kOut +
                  "/room.tum --out " + kOut + "/c.png --no-annotations"),
              0)
        << last_output();
    int c0 = 0, c1 = 0, r0 = 0, r1 = 0;
    const auto at = last_output().find("map cells ");
    ASSERT_NE(at, std::string::npos) << last_output();
    ASSERT_EQ(
        std::sscanf(last_output().c_str() + at, "map cells %d..%d x %d..%d", &c0, &c1, &r0, &r1),
        4);
    ASSERT_EQ(run(kBin + "sextant-map-render --map " + yaml + " --trajectory " + kOut +
                  "/room.tum --out " + kOut + "/f.png --full --no-annotations"),
              0)
        << last_output();
    const cv::Mat crop = cv::imread(kOut + "/c.png", cv::IMREAD_UNCHANGED);
    const cv::Mat annotated = cv::imread(kOut + "/a.png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ(annotated.size(), crop.size());
    cv::Mat marks;
    cv::absdiff(annotated, crop, marks);
    EXPECT_GT(cv::countNonZero(marks.reshape(1)), 0);  // legend and scale bar drawn
    const cv::Mat full = cv::imread(kOut + "/f.png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ(full.cols, m.width);
    ASSERT_EQ(full.rows, m.height);
    ASSERT_EQ(crop.cols, c1 - c0 + 1);
    ASSERT_EQ(crop.rows, r1 - r0 + 1);
    EXPECT_LT(crop.cols, full.cols);  // the room's map has unknown borders to crop
    EXPECT_LT(crop.rows, full.rows);
    const cv::Mat window = full(cv::Rect(c0, m.height - 1 - r1, crop.cols, crop.rows));
    cv::Mat diff;
    cv::absdiff(crop, window, diff);
    EXPECT_EQ(cv::sum(diff), cv::Scalar::all(0));
    std::size_t known = 0, known_in = 0;
    for (int r = 0; r < m.height; ++r)
      for (int c = 0; c < m.width; ++c)
        if (m.at(c, r) >= 0)
          ++known, known_in += (c >= c0 && c <= c1 && r >= r0 && r <= r1) ? 1u : 0u;
    EXPECT_GE(static_cast<double>(known_in), 0.998 * static_cast<double>(known));
  }
  ASSERT_EQ(run(kBin + "sextant-map-compare " + yaml + " " + yaml + " --min-agreement 1"), 0)
      << last_output();
  EXPECT_NE(last_output().find("agreement 1.00000"), std::string::npos);
  mio::GridMap d = m;
  for (auto& v : d.cells)
    if (v == 0) v = -1;
  ASSERT_EQ(mio::write_ros_map(kOut + "/damaged.yaml", d), "");
  EXPECT_EQ(
      run(kBin + "sextant-map-compare " + yaml + " " + kOut + "/damaged.yaml --min-agreement 0.9"),
      1 << 8);
  // Bad input: non-zero exit codes, errors naming the file.
  EXPECT_NE(run(kBin + "sextant-map-from-carmen --log /nonexistent.log --out " + kOut + "/x.yaml"),
            0);
  EXPECT_NE(run(kBin + "sextant-map-render --map /nonexistent.yaml --out " + kOut + "/x.png"), 0);
  EXPECT_NE(last_output().find("nonexistent.yaml"), std::string::npos);
  EXPECT_NE(run(kBin + "sextant-map-compare " + yaml), 0);
  EXPECT_EQ(run(kBin + "sextant-map-compare --help"), 0);
}

// sextant-map-from-carmen: the output folder is made before the work (or refused up front),
// progress is one line per report when stderr is not a terminal, all-zero stamps are warned
// about with file and line, and the no-return code used is printed.
TEST(MapperTools, MapFromCarmenOutputFolderProgressStampsAndNoReturn) {
  if (!std::filesystem::exists(kBin + "sextant-map-from-carmen"))
    GTEST_SKIP() << "missing tools in " << kBin;
  std::filesystem::create_directories(kOut);
  // 1,200 scans in a 6 m x 4 m room; every stamp 0; every 10th beam the no-return code 32.77 m.
  const std::string log = kOut + "/zero_stamps.log";
  {
    std::ofstream f(log);
    f << "# a comment line first\n";
    for (int k = 0; k < 1200; ++k) {
      const double x = 1.0 + 0.003 * k, y = 2.0, th = 0.005 * k;
      f << "FLASER 180";
      for (int i = 0; i < 180; ++i) {
        const double a = th - std::numbers::pi / 2 + i * std::numbers::pi / 180;
        const double dx = std::cos(a), dy = std::sin(a);
        double t = 1e9;
        if (dx > 1e-9) t = std::min(t, (6.0 - x) / dx);
        if (dx < -1e-9) t = std::min(t, (0.0 - x) / dx);
        if (dy > 1e-9) t = std::min(t, (4.0 - y) / dy);
        if (dy < -1e-9) t = std::min(t, (0.0 - y) / dy);
        if (i % 10 == 3)
          f << " 32.77";
        else
          f << " " << t;
      }
      f << " " << x << " " << y << " " << th << " " << x << " " << y << " " << th
        << " 0 nohost 0\n";
    }
  }
  const std::string dir = kOut + "/not/yet/there";
  std::filesystem::remove_all(kOut + "/not");
  const std::string opts = " --resolution 0.1 --no-return-free 0";
  ASSERT_EQ(run(kBin + "sextant-map-from-carmen --log " + log + " --out " + dir + "/m.yaml" + opts),
            0)
      << last_output();
  EXPECT_TRUE(std::filesystem::exists(dir + "/m.yaml"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/m.pgm"));
  const std::string out = last_output();
  EXPECT_EQ(out.find('\r'), std::string::npos) << out;
  EXPECT_NE(out.find("scan 500/1200\nscan 1000/1200\n1200 scans in "), std::string::npos) << out;
  EXPECT_NE(out.find("warning: " + log + ":2: every scan stamp is 0"), std::string::npos) << out;
  EXPECT_NE(out.find("no-return code 32.77 m (peak"), std::string::npos) << out;
  // No-return beams are ignored (--no-return-free 0): cells outside the room stay unknown.
  mio::GridMap m;
  ASSERT_EQ(mio::read_ros_map(dir + "/m.yaml", m), "");
  auto cell = [&](double x, double y) {
    return m.at(static_cast<int>(std::floor((x - m.origin_x) / m.resolution)),
                static_cast<int>(std::floor((y - m.origin_y) / m.resolution)));
  };
  EXPECT_EQ(cell(3.0, 2.0), 0);
  EXPECT_EQ(cell(10.0, 2.0), -1);
  // With the code overridden back to CARMEN's 81.8 m the 32.77 m beams, beyond the 30 m max
  // range, are traced as free space through the walls.
  ASSERT_EQ(run(kBin + "sextant-map-from-carmen --log " + log + " --out " + dir + "/o.yaml" + opts +
                " --no-return-range 81.8"),
            0)
      << last_output();
  EXPECT_NE(last_output().find("no-return code 81.80 m (--no-return-range)"), std::string::npos)
      << last_output();
  mio::GridMap o;
  ASSERT_EQ(mio::read_ros_map(dir + "/o.yaml", o), "");
  EXPECT_EQ(o.at(static_cast<int>(std::floor((10.0 - o.origin_x) / o.resolution)),
                 static_cast<int>(std::floor((2.0 - o.origin_y) / o.resolution))),
            0);

  // A folder that cannot be made (a file is in the way) is refused before the log is read.
  std::ofstream(kOut + "/a_file") << "x";
  EXPECT_EQ(
      run(kBin + "sextant-map-from-carmen --log /nonexistent.log --out " + kOut + "/a_file/m.yaml"),
      1 << 8);
  EXPECT_NE(last_output().find("cannot create the folder"), std::string::npos) << last_output();
}
