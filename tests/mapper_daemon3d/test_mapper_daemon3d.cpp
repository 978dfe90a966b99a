// mapper daemon, 3D path: pose interpolation, lockstep byte-identity on a sextant-lidar3d-sim
// log, the daemon's tree equal to core/octree_mapping fed the same clouds and poses directly,
// the .bt snapshot and the published octomap_t readable by OctoMap, restart from the snapshot.
#include <gtest/gtest.h>
#include <lcm/eventlog.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <sextant/octomap_t.hpp>
#include <sextant/point_cloud_t.hpp>
#include <sextant/pose3d_t.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sextant/map_tools/octree_compare.hpp"
#include "sextant/mapper/pose_buffer3.hpp"
#include "sextant/octree_mapping/octree_mapper.hpp"

namespace mp = sextant::mapper;
namespace om = sextant::octree_mapping;

namespace {
const std::string kOut = SEXTANT_TEST_OUTPUT_DIR;
const std::string kBin = SEXTANT_BINARY_DIR;
const std::string kMapper = kBin + "/daemons/mapper/sextant-mapper";
const std::string kSim = kBin + "/tools/lidar3d_simulator/sextant-lidar3d-sim";
const std::string kWorld = std::string(SEXTANT_SHARED_DATA_DIR) + "/octomap/geb079.bt";
// Daemon settings shared by every run (and by the direct core oracle).
constexpr double kRes = 0.1, kMaxRange = 12.0;
const std::string kArgs =
    " --octree_resolution 0.1 --octree_max_range 12 --octomap_period 0.2 --snapshot_period 1000";

std::string test_dir() {
  const std::string d =
      kOut + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

std::string read_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int run(const std::string& cmd, const std::string& log) {
  return std::system((cmd + " > " + log + " 2>&1").c_str());
}

// A short simulated drive along the 079 corridor: 6 sweeps of 8 x 180 beams.
std::string make_sim_log(const std::string& dir) {
  const std::string log = dir + "/sim.lcm";
  const int rc = run(kSim + " --world " + kWorld + " --lcm " + log +
                         " --poses 6 --rings 8 --beams 180 --max-range 15",
                     dir + "/sim.txt");
  EXPECT_EQ(rc, 0) << read_all(dir + "/sim.txt");
  return log;
}

struct Event {
  std::int64_t timestamp;
  std::string channel;
  std::vector<std::uint8_t> data;
};
std::vector<Event> read_log(const std::string& path) {
  std::vector<Event> out;
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  if (log == nullptr) return out;
  while (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(log)) {
    const auto* d = static_cast<const std::uint8_t*>(ev->data);
    out.push_back({ev->timestamp,
                   std::string(ev->channel, static_cast<std::size_t>(ev->channellen)),
                   std::vector<std::uint8_t>(d, d + ev->datalen)});
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  return out;
}
void write_log(const std::string& path, const std::vector<Event>& events) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  ASSERT_NE(log, nullptr);
  for (const Event& e : events) {
    lcm_eventlog_event_t ev{};
    ev.timestamp = e.timestamp;
    ev.channellen = static_cast<std::int32_t>(e.channel.size());
    ev.channel = const_cast<char*>(e.channel.c_str());
    ev.datalen = static_cast<std::int32_t>(e.data.size());
    ev.data = const_cast<std::uint8_t*>(e.data.data());
    ASSERT_EQ(lcm_eventlog_write_event(log, &ev), 0);
  }
  lcm_eventlog_destroy(log);
}

// The oracle: core/octree_mapping fed every cloud of the log with the pose of the same stamp.
std::unique_ptr<om::OctreeMapper> map_directly(const std::vector<Event>& events,
                                               om::InsertMode mode) {
  om::OctreeConfig c;
  c.resolution = kRes;
  c.max_range = kMaxRange;
  c.mode = mode;
  auto m = std::make_unique<om::OctreeMapper>(c);
  std::map<std::int64_t, om::Pose3> poses;
  for (const Event& e : events) {
    if (e.channel == "GROUND_TRUTH_3D") {
      sextant::pose3d_t p{};
      EXPECT_GT(p.decode(e.data.data(), 0, static_cast<int>(e.data.size())), 0);
      poses[p.utime] = {{p.position[0], p.position[1], p.position[2]},
                        Eigen::Quaterniond(p.orientation[0], p.orientation[1], p.orientation[2],
                                           p.orientation[3])};
    } else if (e.channel == "POINTS") {
      sextant::point_cloud_t pc{};
      EXPECT_GT(pc.decode(e.data.data(), 0, static_cast<int>(e.data.size())), 0);
      std::vector<Eigen::Vector3f> pts;
      for (const auto& q : pc.points) pts.emplace_back(q[0], q[1], q[2]);
      EXPECT_EQ(poses.count(pc.utime), 1u);
      (void)m->insert_cloud(pts, poses[pc.utime]);
    }
  }
  return m;
}

std::unique_ptr<octomap::OcTree> read_ot(const std::string& path) {
  std::unique_ptr<octomap::AbstractOcTree> t(octomap::AbstractOcTree::read(path));
  auto* tree = dynamic_cast<octomap::OcTree*>(t.get());
  if (tree != nullptr) (void)t.release();
  return std::unique_ptr<octomap::OcTree>(tree);
}

bool prerequisites(std::string& why) {
  for (const std::string& p : {kMapper, kSim, kWorld})
    if (!std::filesystem::exists(p)) {
      why = "missing " + p;
      return false;
    }
  return true;
}
}  // namespace

TEST(MapperDaemon3dPoseBuffer, InterpolatesPositionAndSlerpsOrientation) {
  mp::PoseBuffer3 b(8);
  mp::StampedPose3 a, c, out;
  a.utime = 1000;
  a.position = {0.0, 0.0, 1.0};
  c.utime = 2000;
  c.position = {2.0, -4.0, 1.0};
  c.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()));
  ASSERT_TRUE(b.push(a));
  ASSERT_TRUE(b.push(c));
  mp::StampedPose3 bad = c;
  bad.utime = 3000;
  bad.orientation.coeffs() *= 2.0;  // not a unit quaternion
  EXPECT_FALSE(b.push(bad));
  bad = c;
  bad.utime = 1500;  // time going backwards
  EXPECT_FALSE(b.push(bad));
  bad.utime = 4000;
  bad.position.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(b.push(bad));
  ASSERT_EQ(b.at(1250, 600, out), mp::PoseLookup::kOk);
  EXPECT_DOUBLE_EQ(out.position.x(), 0.5);
  EXPECT_DOUBLE_EQ(out.position.y(), -1.0);
  // slerp a quarter of the way from 0 to 90 degrees about z = 22.5 degrees about z.
  const Eigen::AngleAxisd aa(out.orientation);
  EXPECT_NEAR(aa.angle(), std::numbers::pi / 8, 1e-12);
  EXPECT_NEAR(aa.axis().z(), 1.0, 1e-12);
  ASSERT_EQ(b.at(1000, 600, out), mp::PoseLookup::kOk);  // exact stamp: the pose unchanged
  EXPECT_EQ(out.position, a.position);
  EXPECT_EQ(out.orientation.coeffs(), a.orientation.coeffs());
  EXPECT_EQ(b.at(2700, 600, out), mp::PoseLookup::kTooNew);
  EXPECT_EQ(b.at(300, 600, out), mp::PoseLookup::kTooOld);
  EXPECT_EQ(b.at(1500, 400, out), mp::PoseLookup::kTooOld);  // poses 1000 us apart > 2 * 400
}

TEST(MapperDaemon3d, LockstepIdenticalAndTreeEqualsTheCore) {
  std::string why;
  if (!prerequisites(why)) GTEST_SKIP() << why;
  const std::string d = test_dir();
  const std::string sim = make_sim_log(d);
  for (const char* r : {"r1", "r2"})
    ASSERT_EQ(run(kMapper + " --replay_in " + sim + " --replay_out " + d + "/" + r +
                      ".lcm --snapshot_dir " + d + "/snap_" + r + kArgs,
                  d + "/" + r + ".txt"),
              0)
        << read_all(d + "/" + r + ".txt");
  const std::string out1 = read_all(d + "/r1.lcm");
  ASSERT_FALSE(out1.empty());
  EXPECT_EQ(out1, read_all(d + "/r2.lcm")) << "lockstep outputs differ";
  EXPECT_EQ(read_all(d + "/snap_r1/map3d.bt"), read_all(d + "/snap_r2/map3d.bt"));

  const std::vector<Event> in = read_log(sim);
  auto direct = map_directly(in, om::InsertMode::kExact);
  const octomap::OcTree& want = direct->tree();
  ASSERT_GT(want.getNumLeafNodes(), 1000u);
  // The lossless snapshot equals the core leaf for leaf, log-odds included.
  auto got = read_ot(d + "/snap_r1/map3d.ot");
  ASSERT_TRUE(got) << "map3d.ot unreadable";
  const auto c = sextant::map_tools::compare_octrees(*got, want);
  EXPECT_TRUE(c.identical()) << "only_daemon=" << c.only_a << " only_core=" << c.only_b
                             << " log_odds_mismatch=" << c.log_odds_mismatch;
  // The .bt opens with OctoMap's reader and has the same occupancy states.
  octomap::OcTree bt(0.5);
  ASSERT_TRUE(bt.readBinary(d + "/snap_r1/map3d.bt"));
  EXPECT_DOUBLE_EQ(bt.getResolution(), kRes);
  const auto cb = sextant::map_tools::compare_octrees(bt, want);
  EXPECT_EQ(cb.known_either(), c.known_either());
  EXPECT_DOUBLE_EQ(cb.agreement(), 1.0);
  // The last octomap_t published is a .bt payload of the same map.
  const std::vector<Event> out = read_log(d + "/r1.lcm");
  sextant::octomap_t last{};
  int published = 0;
  for (const Event& e : out)
    if (e.channel == "MAP_OCTOMAP") {
      ASSERT_GT(last.decode(e.data.data(), 0, static_cast<int>(e.data.size())), 0);
      ++published;
    }
  ASSERT_GE(published, 1);
  EXPECT_TRUE(last.binary);
  EXPECT_EQ(last.size, static_cast<std::int32_t>(last.data.size()));
  std::istringstream s(std::string(last.data.begin(), last.data.end()), std::ios::binary);
  octomap::OcTree msg_tree(0.5);
  ASSERT_TRUE(msg_tree.readBinary(s));
  EXPECT_GT(msg_tree.getNumLeafNodes(), 100u);
  // Status detail: all six clouds inserted.
  EXPECT_NE(out1.find("clouds_inserted=6"), std::string::npos);
}

TEST(MapperDaemon3d, RestartFromTheSnapshotContinuesTheSameTree) {
  std::string why;
  if (!prerequisites(why)) GTEST_SKIP() << why;
  const std::string d = test_dir();
  const std::string sim = make_sim_log(d);
  const std::vector<Event> in = read_log(sim);
  ASSERT_FALSE(in.empty());
  // First half of the log, then (the "restart") the whole log: the restored snapshot (tree and
  // resume point) makes the daemon skip the clouds it already has and insert the rest.
  const std::int64_t mid = in[in.size() / 2].timestamp;
  std::vector<Event> head;
  for (const Event& e : in)
    if (e.timestamp < mid) head.push_back(e);
  write_log(d + "/head.lcm", head);
  const std::string fast = " --octree_mode fast";
  ASSERT_EQ(run(kMapper + " --replay_in " + d + "/head.lcm --snapshot_dir " + d + "/snap" + kArgs,
                d + "/a.txt"),
            0)
      << read_all(d + "/a.txt");
  ASSERT_EQ(run(kMapper + " --replay_in " + sim + " --replay_out " + d + "/b.lcm --snapshot_dir " +
                    d + "/snap" + kArgs,
                d + "/b.txt"),
            0)
      << read_all(d + "/b.txt");
  const std::string status = read_all(d + "/b.lcm");
  EXPECT_NE(status.find("clouds_inserted=3 "), std::string::npos)
      << "expected 3 of 6 clouds after the restart";
  EXPECT_NE(status.find("skipped_resumed=3 "), std::string::npos);
  auto restarted = read_ot(d + "/snap/map3d.ot");
  ASSERT_TRUE(restarted);
  auto direct = map_directly(in, om::InsertMode::kExact);
  const auto c = sextant::map_tools::compare_octrees(*restarted, direct->tree());
  EXPECT_TRUE(c.identical()) << "agreement " << c.agreement();
  // Fast mode through the daemon: its agreement with the exact tree (measured, printed).
  ASSERT_EQ(
      run(kMapper + " --replay_in " + sim + " --snapshot_dir " + d + "/snap_fast" + kArgs + fast,
          d + "/f.txt"),
      0)
      << read_all(d + "/f.txt");
  auto f = read_ot(d + "/snap_fast/map3d.ot");
  ASSERT_TRUE(f);
  const auto cf = sextant::map_tools::compare_octrees(*f, direct->tree());
  std::printf("fast mode vs exact through the daemon: agreement %.5f of %llu known voxels\n",
              cf.agreement(), static_cast<unsigned long long>(cf.known_either()));
  EXPECT_GE(cf.agreement(), 0.9);
  EXPECT_EQ(cf.a_free_b_occupied + cf.only_a, 0u)
      << "fast mode marks voxels the exact mode does not";
}
