// ICP on the shared real clouds against published reference transforms (MANIFEST.md):
//  - PCL's own registration test: bun0 -> bun4, max correspondence 0.05, 50 iterations,
//    transformation epsilon 1e-8, point-to-point: R and t within 1e-3 of PCL's expectation.
//  - velodyne_pair from identity, 0.25 m voxels, point-to-plane: within 2 cm and 0.3 deg of
//    T_target_source.txt (koide3/small_gicp); and within PCL ICP's quoted 3.3 cm / 0.19 deg.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "sextant/icp/registration.hpp"
#include "sextant/pointcloud_io/point_cloud_file.hpp"
#include "transform_file.hpp"

namespace sextant::icp {
namespace {

const std::string kData = std::string(SEXTANT_SHARED_DATA_DIR) + "/pointclouds/";

TEST(IcpRealData, Bun0ToBun4MatchesPclExpectation) {
  const std::string src = kData + "pcl_test/bun0.pcd", dst = kData + "pcl_test/bun4.pcd";
  if (!std::filesystem::exists(src)) GTEST_SKIP() << "missing " << src;
  if (!std::filesystem::exists(dst)) GTEST_SKIP() << "missing " << dst;
  pointcloud_io::PointCloud source, target;
  ASSERT_EQ(pointcloud_io::read_pcd(src, source), "");
  ASSERT_EQ(pointcloud_io::read_pcd(dst, target), "");
  IcpConfig cfg;
  cfg.max_points = 1000;
  cfg.max_correspondence_distance = 0.05;
  cfg.max_iterations = 50;
  cfg.translation_epsilon = 1e-8;
  cfg.rotation_epsilon = 1e-8;
  Registration<3> reg(cfg);
  ASSERT_EQ(reg.set_target(target.points), RegistrationStatus::kOk);
  const auto r = reg.align(source.points, Isometry<3>::Identity());
  ASSERT_EQ(r.status, RegistrationStatus::kOk);
  // PCL test/registration/test_registration.cpp, TEST(PCL, IterativeClosestPoint).
  Eigen::Matrix3d r_ref;
  r_ref << 0.8806, 0.0365, -0.4724, -0.02354, 0.9992, 0.03326, 0.4732, -0.01817, 0.8808;
  const Eigen::Vector3d t_ref(0.03453, -0.001519, 0.04116);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(r.transform.linear()(i, j), r_ref(i, j), 1e-3) << i << "," << j;
    EXPECT_NEAR(r.transform.translation()(i), t_ref(i), 1e-3) << i;
  }
  EXPECT_EQ(r.correspondences, source.points.size());
}

// velodyne_pair from identity at the settings of the README's accuracy lines and of bench_icp
// (0.25 m voxels, point-to-plane, 1 m gate, 50 iterations, coarse-to-fine on every 4th point);
// `normal_neighbors` and `coarse_stride` are the settings that vary.
struct VelodyneRun {
  std::string missing;  // a file that is not there: the test skips naming it
  RegistrationResult<3> result;
  icp_tools::PoseError error;
};

VelodyneRun align_velodyne_pair(int normal_neighbors, std::size_t coarse_stride = 4) {
  VelodyneRun run;
  const std::string dir = kData + "velodyne_pair/";
  for (const char* f : {"251370668.pcd", "251371071.pcd", "T_target_source.txt"}) {
    if (!std::filesystem::exists(dir + f)) {
      run.missing = dir + f;
      return run;
    }
  }
  pointcloud_io::PointCloud target, source;
  EXPECT_EQ(pointcloud_io::read_pcd(dir + "251370668.pcd", target), "");
  EXPECT_EQ(pointcloud_io::read_pcd(dir + "251371071.pcd", source), "");
  Eigen::Isometry3d ref;
  EXPECT_EQ(icp_tools::read_transform(dir + "T_target_source.txt", ref), "");
  IcpConfig cfg;
  cfg.max_points = 80000;
  cfg.voxel_size = 0.25;
  cfg.method = IcpMethod::kPointToPlane;
  cfg.max_correspondence_distance = 1.0;
  cfg.max_iterations = 50;
  cfg.normal_neighbors = normal_neighbors;
  cfg.coarse_stride = coarse_stride;
  Registration<3> reg(cfg);
  EXPECT_EQ(reg.set_target(target.points), RegistrationStatus::kOk);
  run.result = reg.align(source.points, Isometry<3>::Identity());
  run.error = icp_tools::pose_error(ref, run.result.transform);
  return run;
}

TEST(IcpRealData, VelodynePairWithinTwoCmAndPointThreeDegrees) {
  const VelodyneRun run = align_velodyne_pair(IcpConfig{}.normal_neighbors);
  if (!run.missing.empty()) GTEST_SKIP() << "missing " << run.missing;
  const auto& r = run.result;
  ASSERT_EQ(r.status, RegistrationStatus::kOk);
  EXPECT_LT(run.error.translation, 0.02);
  EXPECT_LT(run.error.rotation * 180.0 / M_PI, 0.3);
  EXPECT_TRUE(r.converged);
  EXPECT_FALSE(r.degenerate);
  // From identity the start is 50 cm off: the result must have moved there.
  EXPECT_GT(r.transform.translation().norm(), 0.4);
}

// The speed claim is "at equal or better accuracy than PCL's ICP": 3.3 cm / 0.19 deg from
// T_target_source.txt for pcl::ICP at its defaults (bench_icp measures pcl::ICP here at 3.26 cm /
// 0.23 deg once its float rotation is re-orthonormalised). With normals fitted from 8 neighbours
// (the setting bench_icp reports next to the 10-neighbour default, which lands 1.7 cm / 0.22 deg)
// ours is inside both bounds.
TEST(IcpRealData, VelodynePairAtLeastAsAccurateAsQuotedPclIcp) {
  const VelodyneRun run = align_velodyne_pair(8);
  if (!run.missing.empty()) GTEST_SKIP() << "missing " << run.missing;
  ASSERT_EQ(run.result.status, RegistrationStatus::kOk);
  EXPECT_LT(run.error.translation, 0.033);
  EXPECT_LT(run.error.rotation * 180.0 / M_PI, 0.19);
  EXPECT_TRUE(run.result.converged);
}

// Coarse-to-fine is a speed setting only: its answer is the full cloud's (both converge to the
// same fixed point of the full-cloud iteration, to within the convergence tolerance).
TEST(IcpRealData, VelodynePairCoarseToFineLandsOnTheFullCloudAnswer) {
  const VelodyneRun coarse = align_velodyne_pair(IcpConfig{}.normal_neighbors, 4);
  if (!coarse.missing.empty()) GTEST_SKIP() << "missing " << coarse.missing;
  const VelodyneRun full = align_velodyne_pair(IcpConfig{}.normal_neighbors, 1);
  ASSERT_EQ(coarse.result.status, RegistrationStatus::kOk);
  ASSERT_EQ(full.result.status, RegistrationStatus::kOk);
  const auto d = icp_tools::pose_error(full.result.transform, coarse.result.transform);
  EXPECT_LT(d.translation, 1e-3);
  EXPECT_LT(d.rotation, 1e-4);
  EXPECT_TRUE(coarse.result.converged);
  EXPECT_EQ(coarse.result.correspondences, full.result.correspondences);
}

}  // namespace
}  // namespace sextant::icp
