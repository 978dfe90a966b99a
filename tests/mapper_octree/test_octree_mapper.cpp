// OctreeMapper: exact mode equals OctoMap's own insertPointCloud leaf for leaf; fast mode
// agreement measured; bad data counted; thread count does not change the result.
#include <gtest/gtest.h>
#include <octomap/octomap.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "sextant/map_tools/octree_compare.hpp"
#include "sextant/octree_mapping/octree_mapper.hpp"

namespace om = sextant::octree_mapping;
namespace mtools = sextant::map_tools;

namespace {

struct Scan {
  std::vector<Eigen::Vector3f> points;  // sensor frame
  om::Pose3 pose;
};

// Seeded synthetic scans of a 10 x 8 x 3 m box room with a pillar, from several poses:
// analytic ray casting against the walls (no OctoMap involved), plus some far points.
std::vector<Scan> room_scans(int nscans, int rings, int beams, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Scan> out;
  for (int s = 0; s < nscans; ++s) {
    Scan sc;
    sc.pose.position = Eigen::Vector3d(1.5 * u(rng), 1.5 * u(rng), 1.0 + 0.3 * u(rng));
    sc.pose.orientation = Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d::UnitZ()) *
                          Eigen::AngleAxisd(0.1 * u(rng), Eigen::Vector3d::UnitX());
    const Eigen::Matrix3d R = sc.pose.orientation.toRotationMatrix();
    for (int r = 0; r < rings; ++r) {
      const double el = -0.5 + 1.0 * r / std::max(1, rings - 1);
      for (int b = 0; b < beams; ++b) {
        const double az = 2.0 * M_PI * b / beams + 0.01 * u(rng);
        const Eigen::Vector3d d_s(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                  std::sin(el));
        const Eigen::Vector3d d = R * d_s;
        const Eigen::Vector3d o = sc.pose.position;
        double t = std::numeric_limits<double>::infinity();
        const double lo[3] = {-5.0, -4.0, 0.0}, hi[3] = {5.0, 4.0, 3.0};
        for (int k = 0; k < 3; ++k) {
          if (d[k] > 1e-9) t = std::min(t, (hi[k] - o[k]) / d[k]);
          if (d[k] < -1e-9) t = std::min(t, (lo[k] - o[k]) / d[k]);
        }
        // Pillar: vertical cylinder r = 0.4 at (3, 2).
        const double px = o.x() - 3.0, py = o.y() - 2.0;
        const double A = d.x() * d.x() + d.y() * d.y(), B = 2 * (px * d.x() + py * d.y()),
                     C = px * px + py * py - 0.16;
        const double disc = B * B - 4 * A * C;
        if (A > 1e-12 && disc >= 0) {
          const double t1 = (-B - std::sqrt(disc)) / (2 * A);
          if (t1 > 0 && t1 < t) t = t1;
        }
        // Every 50th beam: a "window" return far outside (exercises max_range).
        if (b % 50 == 7) t *= 4.0;
        sc.points.push_back((d_s * (t + 0.01 * u(rng))).cast<float>());
      }
    }
    out.push_back(std::move(sc));
  }
  return out;
}

// The reference: what graph2tree does with a ScanNode (transform in float, then insertPointCloud).
std::unique_ptr<octomap::OcTree> reference_tree(const std::vector<Scan>& scans, double res,
                                                double max_range, bool discretize) {
  auto tree = std::make_unique<octomap::OcTree>(res);
  tree->setProbHit(0.7);
  tree->setProbMiss(0.4);
  tree->setClampingThresMin(0.12);
  tree->setClampingThresMax(0.97);
  for (const Scan& s : scans) {
    octomap::Pointcloud pc;
    for (const auto& p : s.points) pc.push_back(p.x(), p.y(), p.z());
    const auto& t = s.pose.position;
    const auto& q = s.pose.orientation;
    const octomath::Pose6D frame(
        octomath::Vector3(static_cast<float>(t.x()), static_cast<float>(t.y()),
                          static_cast<float>(t.z())),
        octomath::Quaternion(static_cast<float>(q.w()), static_cast<float>(q.x()),
                             static_cast<float>(q.y()), static_cast<float>(q.z())));
    const octomap::point3d sensor_origin = frame.inv().transform(frame.trans());
    tree->insertPointCloud(pc, sensor_origin, frame, max_range, false, discretize);
  }
  return tree;
}

om::OctreeConfig config(double res, double max_range, om::InsertMode mode, int threads) {
  om::OctreeConfig c;
  c.resolution = res;
  c.max_range = max_range;
  c.mode = mode;
  c.threads = threads;
  c.expected_keys_per_cloud = 1 << 16;  // small on purpose: exercises growth
  return c;
}

mtools::OctreeComparison run_and_compare(const std::vector<Scan>& scans, const om::OctreeConfig& c,
                                         const octomap::OcTree& ref) {
  om::OctreeMapper m(c);
  for (const Scan& s : scans) {
    const om::CloudStats st = m.insert_cloud(s.points, s.pose);
    EXPECT_FALSE(st.rejected);
  }
  return mtools::compare_octrees(m.tree(), ref);
}

}  // namespace

TEST(MapperOctree, ConfigValidateNamesField) {
  om::OctreeConfig c;
  EXPECT_EQ(c.validate(), "");
  EXPECT_EQ(c.resolution, 0.05);
  EXPECT_EQ(c.max_range, -1.0);
  c.threads = 0;
  EXPECT_NE(c.validate().find("threads"), std::string::npos);
  c = om::OctreeConfig{};
  c.max_range = 0.0;
  EXPECT_NE(c.validate().find("max_range"), std::string::npos);
  EXPECT_THROW(om::OctreeMapper{c}, std::invalid_argument);
}

TEST(MapperOctree, ExactModeEqualsInsertPointCloudLeafForLeaf) {
  const auto scans = room_scans(4, 8, 180, 11);
  for (double max_range : {-1.0, 4.0}) {
    const auto ref = reference_tree(scans, 0.1, max_range, false);
    for (int threads : {1, 2}) {
      const auto cmp =
          run_and_compare(scans, config(0.1, max_range, om::InsertMode::kExact, threads), *ref);
      EXPECT_TRUE(cmp.identical())
          << "max_range " << max_range << " threads " << threads << " only_a " << cmp.only_a
          << " only_b " << cmp.only_b << " mismatch " << cmp.log_odds_mismatch;
      EXPECT_GT(cmp.both_free, 5000u);
      EXPECT_GT(cmp.both_occupied, 500u);
    }
    // And the pruned structure is the same too (same node count).
    om::OctreeMapper m(config(0.1, max_range, om::InsertMode::kExact, 2));
    for (const Scan& s : scans) (void)m.insert_cloud(s.points, s.pose);
    EXPECT_EQ(m.tree().size(), ref->size());
    EXPECT_EQ(m.tree().getNumLeafNodes(), ref->getNumLeafNodes());
  }
}

TEST(MapperOctree, FastModeAgreementWithExact) {
  const auto scans = room_scans(4, 8, 180, 12);
  const auto exact = reference_tree(scans, 0.1, 6.0, false);
  const auto cmp = run_and_compare(scans, config(0.1, 6.0, om::InsertMode::kFast, 2), *exact);
  std::printf(
      "fast vs exact: agreement %.4f of %llu known voxels (only fast %llu, only exact %llu,"
      " free/occ flips %llu)\n",
      cmp.agreement(), static_cast<unsigned long long>(cmp.known_either()),
      static_cast<unsigned long long>(cmp.only_a), static_cast<unsigned long long>(cmp.only_b),
      static_cast<unsigned long long>(cmp.a_free_b_occupied + cmp.a_occupied_b_free));
  EXPECT_GE(cmp.agreement(), 0.95);
  // Its rays are a subset of the exact ones: it never knows a voxel the exact map does not.
  EXPECT_EQ(cmp.only_a, 0u);
  // For comparison, OctoMap's own discretize option (rays to voxel centres) agrees less.
  const auto disc = reference_tree(scans, 0.1, 6.0, true);
  const auto cmp_disc = mtools::compare_octrees(*disc, *exact);
  std::printf("octomap discretize vs exact: agreement %.4f\n", cmp_disc.agreement());
  EXPECT_GT(cmp.agreement(), cmp_disc.agreement());
}

TEST(MapperOctree, BadPoseRejectedBadPointsCounted) {
  om::OctreeMapper m(config(0.1, -1.0, om::InsertMode::kExact, 2));
  std::vector<Eigen::Vector3f> pts = {
      {1, 0, 0}, {std::nanf(""), 0, 0}, {0, std::numeric_limits<float>::infinity(), 0}, {0, 2, 0}};
  om::Pose3 bad;
  bad.position.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(m.insert_cloud(pts, bad).rejected);
  om::Pose3 not_unit;
  not_unit.orientation = Eigen::Quaterniond(2.0, 0.0, 0.0, 0.0);
  EXPECT_TRUE(m.insert_cloud(pts, not_unit).rejected);
  EXPECT_EQ(m.tree().size(), 0u);
  const om::CloudStats st = m.insert_cloud(pts, om::Pose3{});
  EXPECT_FALSE(st.rejected);
  EXPECT_EQ(st.points_invalid, 2u);
  EXPECT_EQ(st.points_used, 2u);
  EXPECT_EQ(st.occupied_keys, 2u);
  // Empty cloud: nothing happens.
  const om::CloudStats e = m.insert_cloud({}, om::Pose3{});
  EXPECT_EQ(e.free_keys + e.occupied_keys, 0u);
  // Points beyond the octree's key range (> 3276.8 m at 0.1 m): skipped and counted.
  std::vector<Eigen::Vector3f> far = {{1e5f, 0, 0}};
  om::OctreeMapper m2(config(0.1, -1.0, om::InsertMode::kExact, 1));
  const om::CloudStats f = m2.insert_cloud(far, om::Pose3{});
  EXPECT_EQ(f.rays_skipped, 1u);
}

TEST(MapperOctree, SphericalScanGraphMatchesGraph2treeInsertion) {
  const std::string path = std::string(SEXTANT_SHARED_DATA_DIR) + "/octomap/spherical_scan.graph";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  octomap::ScanGraph graph;
  ASSERT_TRUE(graph.readBinary(path));
  ASSERT_EQ(graph.size(), 1u);
  std::vector<Scan> scans;
  for (auto it = graph.begin(); it != graph.end(); ++it) {
    Scan s;
    for (size_t i = 0; i < (*it)->scan->size(); ++i) {
      const octomap::point3d& p = (*(*it)->scan)[i];
      s.points.emplace_back(p.x(), p.y(), p.z());
    }
    const octomath::Pose6D& pose = (*it)->pose;
    s.pose.position = Eigen::Vector3d(pose.x(), pose.y(), pose.z());
    s.pose.orientation =
        Eigen::Quaterniond(pose.rot().u(), pose.rot().x(), pose.rot().y(), pose.rot().z());
    scans.push_back(std::move(s));
  }
  ASSERT_EQ(scans[0].points.size(), 10201u);
  const auto ref = reference_tree(scans, 0.1, -1.0, false);
  const auto cmp = run_and_compare(scans, config(0.1, -1.0, om::InsertMode::kExact, 2), *ref);
  EXPECT_TRUE(cmp.identical()) << cmp.only_a << " " << cmp.only_b << " " << cmp.log_odds_mismatch;
  EXPECT_GT(cmp.known_either(), 10000u);
}

TEST(MapperOctree, BinaryTreeRoundTripThroughFile) {
  const auto scans = room_scans(2, 8, 180, 5);
  om::OctreeMapper m(config(0.1, -1.0, om::InsertMode::kExact, 2));
  for (const Scan& s : scans) (void)m.insert_cloud(s.points, s.pose);
  std::filesystem::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  const std::string bt = std::string(SEXTANT_TEST_OUTPUT_DIR) + "/room.bt";
  octomap::OcTree copy(m.tree());
  ASSERT_TRUE(copy.writeBinary(bt));  // .bt = maximum-likelihood free/occupied
  octomap::OcTree back(0.1);
  ASSERT_TRUE(back.readBinary(bt));
  copy.toMaxLikelihood();
  copy.prune();
  const auto cmp = mtools::compare_octrees(back, copy);
  EXPECT_EQ(cmp.only_a + cmp.only_b + cmp.a_free_b_occupied + cmp.a_occupied_b_free, 0u);
  EXPECT_GT(cmp.both_occupied, 100u);
}
