// mapper daemon: pose interpolation, lockstep byte-identity, and restart from a snapshot
// (a run split in two with a restart in between agrees with an uninterrupted run).
#include <gtest/gtest.h>
#include <lcm/eventlog.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <sextant/io/ros_map.hpp>
#include <sextant/laser_scan_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <string>
#include <vector>

#include "room_log.hpp"
#include "sextant/map_tools/grid_compare.hpp"
#include "sextant/mapper/pose_buffer.hpp"

namespace mp = sextant::mapper;
using mapper_test::make_log;

namespace {
const std::string kOut = SEXTANT_TEST_OUTPUT_DIR;
const std::string kExe = std::string(SEXTANT_BINARY_DIR) + "/daemons/mapper/sextant-mapper";

std::string read_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int run_mapper(const std::string& log, const std::string& out, const std::string& snap) {
  const std::string cmd = kExe + " --replay_in " + log + " --replay_out " + out +
                          " --snapshot_dir " + snap +
                          " --origin_x -2 --origin_y -2 --width 200 --height 160 --publish_period 2"
                          " --snapshot_period 1000 > " +
                          out + ".txt 2>&1";
  return std::system(cmd.c_str());
}
}  // namespace

TEST(MapperDaemonPoseBuffer, InterpolatesAndRejects) {
  mp::PoseBuffer b(4);
  mp::StampedPose2 out;
  EXPECT_EQ(b.at(0, 10, out), mp::PoseLookup::kEmpty);
  ASSERT_TRUE(b.push({100, 0.0, 0.0, 3.0}));
  ASSERT_TRUE(b.push({200, 1.0, 2.0, -3.0}));  // shortest way round through +-pi
  EXPECT_FALSE(b.push({150, 0, 0, 0}));        // backwards
  EXPECT_FALSE(b.push({300, std::nan(""), 0, 0}));
  ASSERT_EQ(b.at(150, 100, out), mp::PoseLookup::kOk);
  EXPECT_DOUBLE_EQ(out.x, 0.5);
  EXPECT_DOUBLE_EQ(out.y, 1.0);
  EXPECT_NEAR(std::abs(out.theta), std::numbers::pi, 1e-12);
  EXPECT_EQ(b.at(350, 100, out), mp::PoseLookup::kTooNew);
  ASSERT_EQ(b.at(250, 100, out), mp::PoseLookup::kOk);
  EXPECT_DOUBLE_EQ(out.x, 1.0);
  EXPECT_EQ(b.at(-1, 100, out), mp::PoseLookup::kTooOld);
  for (int i = 3; i < 10; ++i) ASSERT_TRUE(b.push({i * 100, 1.0 * i, 0, 0}));
  EXPECT_EQ(b.size(), 4u);  // ring keeps the newest
  ASSERT_EQ(b.at(650, 100, out), mp::PoseLookup::kOk);
  EXPECT_DOUBLE_EQ(out.x, 6.5);
  EXPECT_EQ(b.at(100, 100, out), mp::PoseLookup::kTooOld);
}

TEST(MapperDaemon, LockstepIsByteIdenticalAndRestartKeepsTheMap) {
  if (!std::filesystem::exists(kExe)) GTEST_SKIP() << "missing " << kExe;
  // Its own folder: the other test cases of this executable run in parallel in kOut.
  const std::string dir = kOut + "/lockstep";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string full = dir + "/full.lcm", first = dir + "/first.lcm",
                    second = dir + "/second.lcm";
  make_log(full, 0, 60);
  make_log(first, 0, 25);
  make_log(second, 25, 60);
  ASSERT_EQ(run_mapper(full, dir + "/a1.lcm", dir + "/snap_a1"), 0)
      << read_all(dir + "/a1.lcm.txt");
  ASSERT_EQ(run_mapper(full, dir + "/a2.lcm", dir + "/snap_a2"), 0);
  const std::string a1 = read_all(dir + "/a1.lcm");
  EXPECT_GT(a1.size(), 1000u);  // grid tiles were published
  EXPECT_EQ(a1, read_all(dir + "/a2.lcm")) << "lockstep outputs differ";
  // "Killed" after the first part: the snapshot written at shutdown is reloaded by the restart.
  ASSERT_EQ(run_mapper(first, dir + "/b1.lcm", dir + "/snap_b"), 0);
  ASSERT_EQ(run_mapper(second, dir + "/b2.lcm", dir + "/snap_b"), 0);
  sextant::map_io::GridMap ma, mb, m1;
  ASSERT_EQ(sextant::map_io::read_ros_map(dir + "/snap_a1/map.yaml", ma), "");
  ASSERT_EQ(sextant::map_io::read_ros_map(dir + "/snap_b/map.yaml", mb), "");
  sextant::map_tools::GridComparison c;
  ASSERT_EQ(sextant::map_tools::compare_grids(ma, mb, c), "");
  EXPECT_GT(c.known_either(), 5000u);
  EXPECT_GE(c.agreement(), 0.99) << "restarted map differs";
  // Without the restore (a fresh snapshot dir for part two) the map would miss part one.
  ASSERT_EQ(run_mapper(second, dir + "/c2.lcm", dir + "/snap_c"), 0);
  ASSERT_EQ(sextant::map_io::read_ros_map(dir + "/snap_c/map.yaml", m1), "");
  ASSERT_EQ(sextant::map_tools::compare_grids(ma, m1, c), "");
  EXPECT_LT(c.agreement(), 0.999);
  // The bad poses were counted, not fatal: the status detail says so.
  EXPECT_NE(read_all(dir + "/a1.lcm").find("bad_pose=2"), std::string::npos);
}
