// icp-odometry in lockstep on the 2D simulator's log: byte-identical replays, the integrated
// pose against GROUND_TRUTH (drift bound measured and stated in README.md), the output against
// the core driven directly on the same scans, and zero steady-state allocations.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "icp_daemon_test_support.hpp"
#include "sextant/lidar_odometry/lidar_odometry.hpp"

using namespace icp_daemon_test;

namespace {

struct Drift {
  double end_translation = 0.0, end_heading = 0.0, max_translation = 0.0, path = 0.0;
  std::size_t poses = 0;
};

// Poses relative to the first one, compared with the truth at the same utimes, also relative.
Drift drift_against_truth(const std::vector<std::pair<std::int64_t, Eigen::Isometry2d>>& est,
                          const std::map<std::int64_t, Eigen::Isometry2d>& truth) {
  Drift d;
  if (est.empty()) return d;
  const auto t0 = truth.find(est.front().first);
  if (t0 == truth.end()) return d;
  const Eigen::Isometry2d e0inv = est.front().second.inverse(), t0inv = t0->second.inverse();
  Eigen::Vector2d last = t0->second.translation();
  for (const auto& [utime, pose] : est) {
    const auto t = truth.find(utime);
    if (t == truth.end()) continue;
    const Eigen::Isometry2d err = (t0inv * t->second).inverse() * (e0inv * pose);
    d.max_translation = std::max(d.max_translation, err.translation().norm());
    d.end_translation = err.translation().norm();
    d.end_heading = std::abs(yaw_of(err));
    d.path += (t->second.translation() - last).norm();
    last = t->second.translation();
    ++d.poses;
  }
  return d;
}

}  // namespace

TEST(IcpDaemon, LockstepTwiceIsByteIdenticalAndFollowsGroundTruth) {
  if (!std::filesystem::exists(kDaemon) || !std::filesystem::exists(kSim)) GTEST_SKIP() << "missing " << kDaemon << " or " << kSim;
  // 25 s = 251 scans, 10.5 m.
  const std::string in = make_sim_log(25.0);
  const std::string a = out_path("a.lcm"), b = out_path("b.lcm");
  ASSERT_EQ(run_daemon(in, a), 0) << read_file(a + ".txt");
  ASSERT_EQ(run_daemon(in, b), 0) << read_file(b + ".txt");
  const std::string bytes = read_file(a);
  ASSERT_GT(bytes.size(), 10000u);
  EXPECT_TRUE(bytes == read_file(b)) << "lockstep outputs differ";

  const auto input = read_log(in);
  const auto output = read_log(a);
  std::map<std::int64_t, Eigen::Isometry2d> truth;
  for (const auto& p : messages<sextant::pose2d_t>(input, "GROUND_TRUTH")) truth[p.utime] = iso2(p.x, p.y, p.theta);
  std::map<std::int64_t, Eigen::Isometry2d> odom_at;
  for (const auto& o : messages<sextant::odometry2d_t>(input, "ODOMETRY")) odom_at[o.utime] = iso2(o.x, o.y, o.theta);
  const auto scans = messages<sextant::laser_scan_t>(input, "LIDAR_FRONT");
  const auto poses = messages<sextant::pose2d_t>(output, "ICP_POSE");
  const auto motions = messages<sextant::scan_registration_t>(output, "ICP_MOTION");
  ASSERT_EQ(motions.size(), scans.size());
  ASSERT_EQ(poses.size(), scans.size());
  std::vector<std::pair<std::int64_t, Eigen::Isometry2d>> est, wheel;
  std::size_t icp = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    EXPECT_EQ(poses[k].frame, "odom");
    est.emplace_back(poses[k].utime, iso2(poses[k].x, poses[k].y, poses[k].theta));
    if (odom_at.count(poses[k].utime)) wheel.emplace_back(poses[k].utime, odom_at[poses[k].utime]);
    icp += motions[k].source == sextant::scan_registration_t::SOURCE_ICP ? 1 : 0;
  }
  EXPECT_EQ(motions.front().source, sextant::scan_registration_t::SOURCE_NONE);
  EXPECT_EQ(icp, scans.size() - 1) << "every scan after the first registers on this clean log";
  const Drift e = drift_against_truth(est, truth), w = drift_against_truth(wheel, truth);
  ASSERT_EQ(e.poses, scans.size());
  ASSERT_EQ(w.poses, scans.size());
  std::printf("sim %.1f m over %zu scans: icp end %.3f m %.2f deg max %.3f m | wheel end %.3f m %.2f deg max %.3f m\n",
              e.path, e.poses, e.end_translation, e.end_heading * 180 / M_PI, e.max_translation, w.end_translation,
              w.end_heading * 180 / M_PI, w.max_translation);
  // Stated bound (README): under 1% of the path everywhere on this run, and better than the wheels.
  EXPECT_LT(e.max_translation, 0.01 * e.path);
  EXPECT_LT(e.end_translation, w.end_translation);
  EXPECT_LT(e.end_heading, 0.5 * M_PI / 180);

  const auto st = last_status(output);
  EXPECT_EQ(st.state, sextant::daemon_status_t::STATE_STOPPING);
  EXPECT_EQ(st.steady_state_allocations, 0) << st.detail;
  EXPECT_NE(st.detail.find("fallbacks=0 "), std::string::npos) << st.detail;
  EXPECT_NE(st.detail.find("odom_guess=" + std::to_string(scans.size() - 1)), std::string::npos) << st.detail;
}

TEST(IcpDaemon, OutputEqualsTheCoreDrivenDirectly) {
  if (!std::filesystem::exists(kDaemon) || !std::filesystem::exists(kSim)) GTEST_SKIP() << "missing " << kDaemon << " or " << kSim;
  const std::string in = make_sim_log(12.0);  // 121 scans: the comparison is per scan
  const std::string out = out_path("out.lcm");
  ASSERT_EQ(run_daemon(in, out), 0) << read_file(out + ".txt");
  const auto input = read_log(in);
  const auto motions = messages<sextant::scan_registration_t>(read_log(out), "ICP_MOTION");
  // The simulator writes odometry at every scan time, so the wheel guess is the odometry delta
  // between consecutive scan times (no interpolation needed here).
  std::map<std::int64_t, Eigen::Isometry2d> odom_at;
  for (const auto& o : messages<sextant::odometry2d_t>(input, "ODOMETRY")) odom_at[o.utime] = iso2(o.x, o.y, o.theta);
  const auto scans = messages<sextant::laser_scan_t>(input, "LIDAR_FRONT");
  ASSERT_EQ(motions.size(), scans.size());
  sextant::lidar_odometry::LidarOdometry<2> core(sextant::lidar_odometry::LidarOdometryConfig{});
  std::vector<Eigen::Vector2d> pts;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const auto& s = scans[k];
    pts.clear();
    for (std::size_t i = 0; i < s.ranges.size(); ++i) {
      const float r = s.ranges[i];
      if (!(std::isfinite(r) && r >= s.range_min && r > 0.0f && r < s.range_max)) continue;
      const double a = static_cast<double>(s.angle_min) + static_cast<double>(i) * static_cast<double>(s.angle_increment);
      pts.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    ASSERT_TRUE(odom_at.count(s.utime)) << "scan " << k;
    Eigen::Isometry2d delta = Eigen::Isometry2d::Identity();
    if (k > 0) delta = odom_at[scans[k - 1].utime].inverse() * odom_at[s.utime];
    const auto r = core.step(pts, k > 0 ? &delta : nullptr);
    const auto& m = motions[k];
    ASSERT_EQ(m.utime, s.utime);
    ASSERT_EQ(m.reference_utime, k > 0 ? scans[k - 1].utime : s.utime);
    EXPECT_NEAR(m.translation[0], r.delta.translation().x(), 1e-9) << k;
    EXPECT_NEAR(m.translation[1], r.delta.translation().y(), 1e-9) << k;
    EXPECT_NEAR(2.0 * std::atan2(m.orientation[3], m.orientation[0]), yaw_of(r.delta), 1e-9) << k;
    EXPECT_NEAR(m.cov[0], r.covariance(0, 0), 1e-12) << k;
    EXPECT_NEAR(m.cov[35], r.covariance(2, 2), 1e-12) << k;
    EXPECT_EQ(m.points, static_cast<int>(r.scan_points)) << k;
    EXPECT_EQ(m.degenerate, r.degenerate) << k;
    EXPECT_FLOAT_EQ(m.inlier_ratio, static_cast<float>(r.inlier_ratio)) << k;
    if (k > 0) {
      EXPECT_GT(m.cov[0], 0.0) << "registered scans carry a covariance";
    }
  }
}
