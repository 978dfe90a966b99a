// 2D lidar odometry fused with the wheel odometry on real scans: the first 1500 scans of the
// raw Freiburg-079 log (Radish, CC-BY; `radish/` in the shared data folder), scored against the
// corrected log's poses of the same scans (matched by identical ranges) with the segment errors
// and the covariance NEES of sextant-lidar-odometry-eval. Measured with the defaults: 1 m ratio
// to the wheel error t 0.205 h 0.205, 10 m t 0.060 h 0.100, mean NEES 8.4 (538 with
// covariance_scale 1); the bounds leave a margin of ~1.5x, so a broken fusion, registration or
// covariance calibration fails them.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "motion_nees.hpp"
#include "segment_errors.hpp"
#include "sextant/datasets/carmen_reader.hpp"
#include "sextant/datasets/scan_matching.hpp"
#include "sextant/lidar_odometry/lidar_odometry.hpp"

namespace sextant::lidar_odometry {
namespace {

namespace ds = sextant::datasets;

const std::string kRaw = std::string(SEXTANT_SHARED_DATA_DIR) + "/radish/fr079.clf.bz2";
const std::string kCorrected =
    std::string(SEXTANT_SHARED_DATA_DIR) + "/radish/freiburg-079-corrected.log.gz";
constexpr std::size_t kScans = 1500;

Eigen::Isometry2d to_iso(const ds::Pose2& p) {
  Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
  t.linear() = Eigen::Rotation2Dd(p.theta).toRotationMatrix();
  t.translation() = Eigen::Vector2d(p.x, p.y);
  return t;
}

struct Scored {
  icp_tools::SegmentErrors lidar1, wheel1, lidar10, wheel10;
  icp_tools::NeesSummary nees;
  std::size_t fused = 0;
};

Scored run(const ds::CarmenLog& raw, const ds::CarmenLog& corr, const LidarOdometryConfig& cfg) {
  LidarOdometry<2> lo(cfg);
  const std::size_t n = std::min(kScans, raw.front_scans.size());
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(1024);
  std::vector<Eigen::Isometry2d> pose(n), motion(n, Eigen::Isometry2d::Identity());
  std::vector<Eigen::Matrix3d> cov(n, Eigen::Matrix3d::Zero());
  Scored out;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& s = raw.front_scans[k];
    pts.clear();
    for (std::size_t b = 0; b < s.ranges.size(); ++b) {
      const double r = s.ranges[b];
      if (!(r < s.max_range)) continue;
      const double a = s.angle_min + static_cast<double>(b) * s.angle_increment;
      pts.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    const Eigen::Isometry2d delta =
        k > 0 ? Eigen::Isometry2d(to_iso(raw.front_scans[k - 1].laser_pose).inverse() *
                                  to_iso(s.laser_pose))
              : Eigen::Isometry2d::Identity();
    const auto r = lo.step(pts, k > 0 ? &delta : nullptr);
    out.fused += r.fused ? 1 : 0;
    pose[k] = r.pose;
    motion[k] = r.delta;
    cov[k] = r.covariance;
  }
  std::vector<Eigen::Isometry2d> ref, est, wheel;
  std::vector<std::size_t> index;
  for (const auto& m : ds::match_scans_by_ranges(raw.front_scans, corr.front_scans)) {
    if (m.raw_index >= n) continue;
    ref.push_back(to_iso(corr.front_scans[m.corrected_index].laser_pose));
    est.push_back(pose[m.raw_index]);
    wheel.push_back(to_iso(raw.front_scans[m.raw_index].laser_pose));
    index.push_back(m.raw_index);
  }
  out.lidar1 = icp_tools::segment_errors(ref, est, 1.0);
  out.wheel1 = icp_tools::segment_errors(ref, wheel, 1.0);
  out.lidar10 = icp_tools::segment_errors(ref, est, 10.0);
  out.wheel10 = icp_tools::segment_errors(ref, wheel, 10.0);
  out.nees = icp_tools::relative_motion_nees(motion, cov, index, ref);
  return out;
}

TEST(IcpLidarOdometryRealData, Fr079FusedOdometryBeatsTheWheelsWithAConsistentCovariance) {
  if (!std::filesystem::exists(kRaw)) GTEST_SKIP() << "missing " << kRaw;
  if (!std::filesystem::exists(kCorrected)) GTEST_SKIP() << "missing " << kCorrected;
  ds::CarmenLog raw, corr;
  ASSERT_EQ(ds::read_carmen_log(kRaw, raw), "");
  ASSERT_EQ(ds::read_carmen_log(kCorrected, corr), "");
  const Scored r = run(raw, corr, LidarOdometryConfig{});
  std::printf(
      "fr079 first %zu scans: 1 m ratio t %.3f h %.3f, 10 m ratio t %.3f h %.3f, NEES mean %.2f "
      "median %.2f "
      "(%zu steps), fused %zu\n",
      kScans, r.lidar1.mean_translation / r.wheel1.mean_translation,
      r.lidar1.mean_heading / r.wheel1.mean_heading,
      r.lidar10.mean_translation / r.wheel10.mean_translation,
      r.lidar10.mean_heading / r.wheel10.mean_heading, r.nees.mean, r.nees.median, r.nees.steps,
      r.fused);
  ASSERT_GT(r.lidar1.segments, 1000u);
  EXPECT_GT(r.fused, kScans - 10);
  EXPECT_LT(r.lidar1.mean_translation, 0.30 * r.wheel1.mean_translation);
  EXPECT_LT(r.lidar1.mean_heading, 0.30 * r.wheel1.mean_heading);
  EXPECT_LT(r.lidar10.mean_translation, 0.15 * r.wheel10.mean_translation);
  EXPECT_LT(r.lidar10.mean_heading, 0.20 * r.wheel10.mean_heading);
  EXPECT_GT(r.nees.steps, 1000u);
  // Calibrated on the whole Intel and FR-079 logs (covariance_scale): within an order of
  // magnitude of 3 here, where the uncalibrated covariance gives ~540.
  EXPECT_GT(r.nees.mean, 1.0);
  EXPECT_LT(r.nees.mean, 30.0);
}

}  // namespace
}  // namespace sextant::lidar_odometry
