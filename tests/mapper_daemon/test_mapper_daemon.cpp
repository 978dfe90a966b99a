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
#include <sextant/laser_scan_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <string>
#include <vector>

#include <sextant/map_io/ros_map.hpp>

#include "sextant/map_tools/grid_compare.hpp"
#include "sextant/mapper/pose_buffer.hpp"

namespace mp = sextant::mapper;

namespace {
const std::string kOut = SEXTANT_TEST_OUTPUT_DIR;
const std::string kExe = std::string(SEXTANT_BINARY_DIR) + "/daemons/mapper/mapper";

double room_cast(double x, double y, double a) {  // 6 m x 4 m box
  const double dx = std::cos(a), dy = std::sin(a);
  double t = 1e9;
  if (dx > 1e-9) t = std::min(t, (6.0 - x) / dx);
  if (dx < -1e-9) t = std::min(t, (0.0 - x) / dx);
  if (dy > 1e-9) t = std::min(t, (4.0 - y) / dy);
  if (dy < -1e-9) t = std::min(t, (0.0 - y) / dy);
  return t;
}

template <class Msg>
void write(lcm_eventlog_t* log, const char* ch, const Msg& m) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
  (void)m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  lcm_eventlog_event_t ev{};
  ev.timestamp = m.utime;
  ev.channellen = static_cast<std::int32_t>(std::strlen(ch));
  ev.channel = const_cast<char*>(ch);
  ev.datalen = static_cast<std::int32_t>(buf.size());
  ev.data = buf.data();
  ASSERT_EQ(lcm_eventlog_write_event(log, &ev), 0);
}

// Scans k in [k0, k1) of a robot driving around the room; the pose of scan k is sent after it
// (as the log player does for a CARMEN line), plus a NaN pose and a backwards pose.
void make_log(const std::string& path, int k0, int k1) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  ASSERT_NE(log, nullptr);
  for (int k = k0; k < k1; ++k) {
    const double x = 3.0 + 2.0 * std::cos(0.1 * k), y = 2.0 + 1.2 * std::sin(0.1 * k), th = 0.1 * k + 1.6;
    const std::int64_t t = 1'000'000 + k * 200'000;
    sextant::laser_scan_t s{};
    s.utime = t;
    s.frame = "laser_front";
    s.angle_min = static_cast<float>(-std::numbers::pi / 2);
    s.angle_increment = static_cast<float>(std::numbers::pi / 180);
    s.range_min = 0.0f;
    s.range_max = 81.8f;
    s.nranges = 180;
    for (int i = 0; i < 180; ++i) s.ranges.push_back(static_cast<float>(room_cast(x, y, th + s.angle_min + i * s.angle_increment)));
    s.nintensities = 0;
    write(log, "LIDAR_FRONT", s);
    sextant::pose2d_t p{};
    p.utime = t;
    p.frame = "map";
    p.child_frame = "laser_front";
    p.x = x; p.y = y; p.theta = th;
    write(log, "POSE_RECORDED", p);
    if (k == k0 + 3) {
      sextant::pose2d_t bad = p;
      bad.utime = t + 1;
      bad.x = std::numeric_limits<double>::quiet_NaN();
      write(log, "POSE_RECORDED", bad);
      bad = p;
      bad.utime = t - 50'000;  // time going backwards
      write(log, "POSE_RECORDED", bad);
    }
  }
  lcm_eventlog_destroy(log);
}

std::string read_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int run_mapper(const std::string& log, const std::string& out, const std::string& snap) {
  const std::string cmd = kExe + " --replay_in " + log + " --replay_out " + out + " --snapshot_dir " + snap +
                          " --origin_x -2 --origin_y -2 --width 200 --height 160 --publish_period 2"
                          " --snapshot_period 1000 > " + out + ".txt 2>&1";
  return std::system(cmd.c_str());
}
}  // namespace

TEST(MapperDaemonPoseBuffer, InterpolatesAndRejects) {
  mp::PoseBuffer b(4);
  mp::StampedPose2 out;
  EXPECT_EQ(b.at(0, 10, out), mp::PoseLookup::kEmpty);
  ASSERT_TRUE(b.push({100, 0.0, 0.0, 3.0}));
  ASSERT_TRUE(b.push({200, 1.0, 2.0, -3.0}));  // shortest way round through +-pi
  EXPECT_FALSE(b.push({150, 0, 0, 0}));       // backwards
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
  std::filesystem::remove_all(kOut);
  std::filesystem::create_directories(kOut);
  const std::string full = kOut + "/full.lcm", first = kOut + "/first.lcm", second = kOut + "/second.lcm";
  make_log(full, 0, 60);
  make_log(first, 0, 25);
  make_log(second, 25, 60);
  ASSERT_EQ(run_mapper(full, kOut + "/a1.lcm", kOut + "/snap_a1"), 0) << read_all(kOut + "/a1.lcm.txt");
  ASSERT_EQ(run_mapper(full, kOut + "/a2.lcm", kOut + "/snap_a2"), 0);
  const std::string a1 = read_all(kOut + "/a1.lcm");
  EXPECT_GT(a1.size(), 1000u);  // grid tiles were published
  EXPECT_EQ(a1, read_all(kOut + "/a2.lcm")) << "lockstep outputs differ";
  // "Killed" after the first part: the snapshot written at shutdown is reloaded by the restart.
  ASSERT_EQ(run_mapper(first, kOut + "/b1.lcm", kOut + "/snap_b"), 0);
  ASSERT_EQ(run_mapper(second, kOut + "/b2.lcm", kOut + "/snap_b"), 0);
  sextant::map_io::GridMap ma, mb, m1;
  ASSERT_EQ(sextant::map_io::read_ros_map(kOut + "/snap_a1/map.yaml", ma), "");
  ASSERT_EQ(sextant::map_io::read_ros_map(kOut + "/snap_b/map.yaml", mb), "");
  sextant::map_tools::GridComparison c;
  ASSERT_EQ(sextant::map_tools::compare_grids(ma, mb, c), "");
  EXPECT_GT(c.known_either(), 5000u);
  EXPECT_GE(c.agreement(), 0.99) << "restarted map differs";
  // Without the restore (a fresh snapshot dir for part two) the map would miss part one.
  ASSERT_EQ(run_mapper(second, kOut + "/c2.lcm", kOut + "/snap_c"), 0);
  ASSERT_EQ(sextant::map_io::read_ros_map(kOut + "/snap_c/map.yaml", m1), "");
  ASSERT_EQ(sextant::map_tools::compare_grids(ma, m1, c), "");
  EXPECT_LT(c.agreement(), 0.999);
  // The bad poses were counted, not fatal: the status detail says so.
  EXPECT_NE(read_all(kOut + "/a1.lcm").find("bad_pose=2"), std::string::npos);
}
