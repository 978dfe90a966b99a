// The 3D lidar simulator in geb079.bt and the exact OctoMap mode against graph2tree itself.
#include <gtest/gtest.h>
#include <lcm/eventlog.h>
#include <octomap/octomap.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sextant/point_cloud_t.hpp>
#include <sextant/pose3d_t.hpp>
#include <string>
#include <vector>

#include "sextant/lidar3d_simulator/lidar3d_simulator.hpp"
#include "sextant/map_tools/octree_compare.hpp"
#include "sextant/octree_mapping/octree_mapper.hpp"

namespace sim = sextant::lidar3d_simulator;
namespace om = sextant::octree_mapping;

namespace {

const std::string kWorld = std::string(SEXTANT_SHARED_DATA_DIR) + "/octomap/geb079.bt";
const std::string kOut = SEXTANT_TEST_OUTPUT_DIR;

std::unique_ptr<octomap::OcTree> load_world() {
  auto w = std::make_unique<octomap::OcTree>(0.1);
  if (!w->readBinary(kWorld)) return nullptr;
  return w;
}

sim::LidarConfig small_lidar() {
  sim::LidarConfig c;
  c.rings = 8;
  c.beams_per_ring = 180;
  c.max_range = 12.0;
  return c;
}

std::vector<sim::SimPose> corridor(int n) {
  return sim::poses_along_path({{-5.0, -0.75, 1.0}, {10.0, -0.75, 1.0}}, n, 0, 100000);
}

// Our exact mapper fed from a .graph file read back with OctoMap's reader (the same floats
// graph2tree sees).
std::unique_ptr<om::OctreeMapper> map_graph(const std::string& graph_path, double res,
                                            double max_range) {
  octomap::ScanGraph graph;
  if (!graph.readBinary(graph_path)) return nullptr;
  om::OctreeConfig c;
  c.resolution = res;
  c.max_range = max_range;
  auto m = std::make_unique<om::OctreeMapper>(c);
  std::vector<Eigen::Vector3f> pts;
  for (auto it = graph.begin(); it != graph.end(); ++it) {
    pts.clear();
    for (size_t i = 0; i < (*it)->scan->size(); ++i) {
      const octomap::point3d& p = (*(*it)->scan)[i];
      pts.emplace_back(p.x(), p.y(), p.z());
    }
    const octomath::Pose6D& pose = (*it)->pose;
    om::Pose3 p3;
    p3.position = Eigen::Vector3d(pose.x(), pose.y(), pose.z());
    p3.orientation =
        Eigen::Quaterniond(pose.rot().u(), pose.rot().x(), pose.rot().y(), pose.rot().z());
    (void)m->insert_cloud(pts, p3);
  }
  return m;
}

}  // namespace

TEST(MapperLidar3d, SimulatedPointsLieOnOccupiedVoxels) {
  if (!std::filesystem::exists(kWorld)) GTEST_SKIP() << "missing " << kWorld;
  const auto world = load_world();
  ASSERT_NE(world, nullptr);
  sim::Lidar3dSimulator lidar(*world, small_lidar());
  std::vector<Eigen::Vector3f> pts;
  const auto poses = corridor(3);
  std::size_t total = 0, on_surface = 0;
  for (const auto& p : poses) {
    ASSERT_GT(lidar.scan(p, pts), 1000u);  // a corridor: most of 1440 rays hit within 12 m
    const Eigen::Matrix3d R = p.orientation.toRotationMatrix();
    for (const auto& ps : pts) {
      const Eigen::Vector3d pw = R * ps.cast<double>() + p.position;
      EXPECT_LE(ps.norm(), 12.0f + 0.2f);
      // The point is the ray's entry into the occupied voxel that stopped it: 1 mm further along
      // the ray is inside that voxel.
      const Eigen::Vector3d q = pw + 1e-3 * (pw - p.position).normalized();
      const octomap::OcTreeNode* n = world->search(q.x(), q.y(), q.z());
      ++total;
      if (n != nullptr && world->isNodeOccupied(n)) ++on_surface;
    }
  }
  EXPECT_GE(static_cast<double>(on_surface) / static_cast<double>(total), 0.98);
}

TEST(MapperLidar3d, ExactModeEqualsGraph2treeLeafForLeaf) {
  if (!std::filesystem::exists(kWorld)) GTEST_SKIP() << "missing " << kWorld;
  if (std::system("command -v graph2tree > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "missing graph2tree";
  const auto world = load_world();
  ASSERT_NE(world, nullptr);
  std::filesystem::create_directories(kOut);
  sim::Lidar3dSimulator lidar(*world, small_lidar());
  const auto poses = corridor(3);
  std::vector<std::vector<Eigen::Vector3f>> scans(poses.size());
  for (std::size_t k = 0; k < poses.size(); ++k) (void)lidar.scan(poses[k], scans[k]);
  const std::string graph = kOut + "/small.graph";
  ASSERT_EQ(sim::write_scan_graph(graph, poses, scans), "");
  const std::string bt = kOut + "/small_g2t.bt";
  const std::string cmd = "graph2tree -i " + graph + " -o " + bt +
                          " -res 0.1 -m 8 -clamping 0.12 0.97 -sensor 0.4 0.7 > " + kOut +
                          "/g2t.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::unique_ptr<octomap::AbstractOcTree> full(octomap::AbstractOcTree::read(bt + ".ot"));
  auto* ref = dynamic_cast<octomap::OcTree*>(full.get());
  ASSERT_NE(ref, nullptr);

  auto ours = map_graph(graph, 0.1, 8.0);
  ASSERT_NE(ours, nullptr);
  const auto cmp = sextant::map_tools::compare_octrees(ours->tree(), *ref);
  EXPECT_TRUE(cmp.identical()) << "only ours " << cmp.only_a << ", only graph2tree " << cmp.only_b
                               << ", log-odds mismatches " << cmp.log_odds_mismatch;
  EXPECT_GT(cmp.both_occupied, 1000u);
  EXPECT_EQ(ours->tree().size(), ref->size());  // same pruned structure

  // And the .bt (maximum likelihood) written through the tree API equals graph2tree's .bt.
  octomap::OcTree ml(ours->tree());
  const std::string our_bt = kOut + "/small_ours.bt";
  ASSERT_TRUE(ml.writeBinary(our_bt));
  octomap::OcTree a(0.1), b(0.1);
  ASSERT_TRUE(a.readBinary(our_bt));
  ASSERT_TRUE(b.readBinary(bt));
  const auto cmp_bt = sextant::map_tools::compare_octrees(a, b);
  EXPECT_EQ(cmp_bt.only_a + cmp_bt.only_b + cmp_bt.a_free_b_occupied + cmp_bt.a_occupied_b_free,
            0u);
  EXPECT_EQ(a.size(), b.size());
}

TEST(MapperLidar3d, CliWritesLcmLogAndGraph) {
  if (!std::filesystem::exists(kWorld)) GTEST_SKIP() << "missing " << kWorld;
  const std::string exe =
      std::string(SEXTANT_BINARY_DIR) + "/tools/lidar3d_simulator/sextant-lidar3d-sim";
  if (!std::filesystem::exists(exe)) GTEST_SKIP() << "missing " << exe;
  std::filesystem::create_directories(kOut);
  const std::string log = kOut + "/cli.lcmlog", graph = kOut + "/cli.graph";
  const std::string cmd = exe + " --world " + kWorld + " --lcm " + log + " --graph " + graph +
                          " --poses 2 --rings 4 --beams 90 --max-range 10 > " + kOut +
                          "/cli.out 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  // Bad input: non-zero exit.
  EXPECT_NE(std::system((exe + " --world /nonexistent.bt --graph x > /dev/null 2>&1").c_str()), 0);
  EXPECT_NE(
      std::system((exe + " --world " + kWorld + " --rings abc --graph x > /dev/null 2>&1").c_str()),
      0);

  lcm_eventlog_t* in = lcm_eventlog_create(log.c_str(), "r");
  ASSERT_NE(in, nullptr);
  int clouds = 0, poses = 0;
  std::int64_t last_cloud_utime = -1;
  while (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(in)) {
    const std::string ch(ev->channel, static_cast<std::size_t>(ev->channellen));
    if (ch == "POINTS") {
      sextant::point_cloud_t pc;
      ASSERT_GE(pc.decode(ev->data, 0, ev->datalen), 0);
      EXPECT_GT(pc.npoints, 100);
      EXPECT_EQ(pc.frame, "lidar");
      last_cloud_utime = pc.utime;
      ++clouds;
    } else if (ch == "GROUND_TRUTH_3D") {
      sextant::pose3d_t p;
      ASSERT_GE(p.decode(ev->data, 0, ev->datalen), 0);
      EXPECT_NEAR(p.position[2], 1.0, 1e-9);
      ++poses;
    }
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(in);
  EXPECT_EQ(clouds, 2);
  EXPECT_EQ(poses, 2);
  EXPECT_EQ(last_cloud_utime, 1'100'000);  // utime0 1 s + 1 sweep at 10 Hz
  octomap::ScanGraph g;
  ASSERT_TRUE(g.readBinary(graph));
  EXPECT_EQ(g.size(), 2u);
}
