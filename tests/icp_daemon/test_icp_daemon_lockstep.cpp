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
  if (!std::filesystem::exists(kDaemon) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kDaemon << " or " << kSim;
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
  for (const auto& p : messages<sextant::pose2d_t>(input, "GROUND_TRUTH"))
    truth[p.utime] = iso2(p.x, p.y, p.theta);
  std::map<std::int64_t, Eigen::Isometry2d> odom_at;
  for (const auto& o : messages<sextant::odometry2d_t>(input, "ODOMETRY"))
    odom_at[o.utime] = iso2(o.x, o.y, o.theta);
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
  std::printf(
      "sim %.1f m over %zu scans: icp end %.3f m %.2f deg max %.3f m | wheel end %.3f m %.2f deg "
      "max %.3f m\n",
      e.path, e.poses, e.end_translation, e.end_heading * 180 / M_PI, e.max_translation,
      w.end_translation, w.end_heading * 180 / M_PI, w.max_translation);
  // Stated bound (README): under 1% of the path everywhere on this run, and better than the wheels.
  EXPECT_LT(e.max_translation, 0.01 * e.path);
  EXPECT_LT(e.end_translation, w.end_translation);
  EXPECT_LT(e.end_heading, 0.5 * M_PI / 180);

  const auto st = last_status(output);
  EXPECT_EQ(st.state, sextant::daemon_status_t::STATE_STOPPING);
  EXPECT_EQ(st.steady_state_allocations, 0) << st.detail;
  EXPECT_NE(st.detail.find("fallbacks=0 "), std::string::npos) << st.detail;
  EXPECT_NE(st.detail.find("odom_guess=" + std::to_string(scans.size() - 1)), std::string::npos)
      << st.detail;
}

TEST(IcpDaemon, OutputEqualsTheCoreDrivenDirectly) {
  if (!std::filesystem::exists(kDaemon) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kDaemon << " or " << kSim;
  const std::string in = make_sim_log(12.0);  // 121 scans: the comparison is per scan
  const std::string out = out_path("out.lcm");
  ASSERT_EQ(run_daemon(in, out), 0) << read_file(out + ".txt");
  const auto input = read_log(in);
  const auto motions = messages<sextant::scan_registration_t>(read_log(out), "ICP_MOTION");
  // The simulator writes odometry at every scan time, so the wheel guess is the odometry delta
  // between consecutive scan times (no interpolation needed here).
  std::map<std::int64_t, Eigen::Isometry2d> odom_at;
  for (const auto& o : messages<sextant::odometry2d_t>(input, "ODOMETRY"))
    odom_at[o.utime] = iso2(o.x, o.y, o.theta);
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
      const double a = static_cast<double>(s.angle_min) +
                       static_cast<double>(i) * static_cast<double>(s.angle_increment);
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

namespace {

// (x, y, theta) of a 2D isometry.
Eigen::Vector3d xyt(const Eigen::Isometry2d& t) {
  return {t.translation().x(), t.translation().y(), yaw_of(t)};
}

// ICP_MOTION's T_reference_current and its (x, y, yaw) covariance.
Eigen::Isometry2d motion_delta(const sextant::scan_registration_t& m) {
  return iso2(m.translation[0], m.translation[1],
              2.0 * std::atan2(m.orientation[3], m.orientation[0]));
}
Eigen::Matrix3d motion_cov(const sextant::scan_registration_t& m) {
  constexpr int idx[3] = {0, 1, 5};
  Eigen::Matrix3d c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c(i, j) = m.cov[static_cast<std::size_t>(idx[i] * 6 + idx[j])];
  return c;
}

}  // namespace

// ICP_ODOMETRY is ICP_POSE as odometry2d_t: the same pose bit for bit, the composition of the
// ICP_MOTION deltas, and a covariance equal to the first-order propagation of the motions'
// covariances computed here independently, by numerical Jacobians of the composed pose with
// respect to each motion's right increment (exp(eta) = (R(eta_theta), eta_t), the core's).
// A laser offset in base_link makes the sensor -> base conversion part of what is checked.
TEST(IcpDaemon, OdometryOutputIsTheIntegratedMotion) {
  if (!std::filesystem::exists(kDaemon) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kDaemon << " or " << kSim;
  const std::string in = make_sim_log(12.0);  // 121 scans
  const std::string out = out_path("out.lcm");
  const double sx = 0.15, sy = -0.05, syaw = 0.1;
  ASSERT_EQ(run_daemon(in, out, "--sensor_x 0.15 --sensor_y -0.05 --sensor_yaw 0.1"), 0)
      << read_file(out + ".txt");
  const auto output = read_log(out);
  const auto poses = messages<sextant::pose2d_t>(output, "ICP_POSE");
  const auto odo = messages<sextant::odometry2d_t>(output, "ICP_ODOMETRY");
  const auto motions = messages<sextant::scan_registration_t>(output, "ICP_MOTION");
  ASSERT_EQ(odo.size(), poses.size());
  ASSERT_EQ(motions.size(), poses.size());
  ASSERT_GT(odo.size(), 100u);
  const Eigen::Isometry2d base_T_sensor = iso2(sx, sy, syaw),
                          sensor_T_base = base_T_sensor.inverse();
  const Eigen::Isometry2d start = iso2(odo[0].x, odo[0].y, odo[0].theta);
  Eigen::Isometry2d chain = Eigen::Isometry2d::Identity();  // Delta_1 ... Delta_k of the sensor
  std::size_t registered = 0;
  for (std::size_t k = 0; k < odo.size(); ++k) {
    const auto& o = odo[k];
    EXPECT_EQ(o.utime, poses[k].utime);
    EXPECT_EQ(o.frame, "odom");
    EXPECT_EQ(o.child_frame, "base_link");
    // The same pose as ICP_POSE, bit for bit.
    ASSERT_EQ(o.x, poses[k].x) << k;
    ASSERT_EQ(o.y, poses[k].y) << k;
    ASSERT_EQ(o.theta, poses[k].theta) << k;
    // The accumulated motion.
    if (k > 0) chain = chain * motion_delta(motions[k]);
    registered += motions[k].source == sextant::scan_registration_t::SOURCE_ICP;
    const Eigen::Isometry2d composed = start * base_T_sensor * chain * sensor_T_base;
    EXPECT_NEAR(o.x, composed.translation().x(), 1e-9) << k;
    EXPECT_NEAR(o.y, composed.translation().y(), 1e-9) << k;
    EXPECT_NEAR(std::remainder(o.theta - yaw_of(composed), 2 * M_PI), 0.0, 1e-9) << k;
    // Velocities over the scan interval, in base_link.
    if (k == 0) {
      EXPECT_EQ(o.v, 0.0);
      EXPECT_EQ(o.omega, 0.0);
      for (double c : o.cov) EXPECT_EQ(c, 0.0) << "the first pose is exact";
    } else {
      const double dt = 1e-6 * static_cast<double>(o.utime - odo[k - 1].utime);
      const Eigen::Isometry2d step =
          iso2(odo[k - 1].x, odo[k - 1].y, odo[k - 1].theta).inverse() * iso2(o.x, o.y, o.theta);
      EXPECT_NEAR(o.v, step.translation().x() / dt, 1e-6) << k;
      EXPECT_NEAR(o.omega, yaw_of(step) / dt, 1e-6) << k;
    }
  }
  EXPECT_EQ(registered, odo.size() - 1) << "every scan after the first registers";
  // Covariance at a few scans: sum over the motions i <= k of J_i C_i J_i^T, J_i by central
  // differences of the composed base pose with respect to motion i's right increment.
  for (std::size_t k : {std::size_t{1}, std::size_t{10}, std::size_t{60}, odo.size() - 1}) {
    auto pose_with = [&](std::size_t i, const Eigen::Vector3d& eta) {
      Eigen::Isometry2d c = Eigen::Isometry2d::Identity();
      for (std::size_t j = 1; j <= k; ++j) {
        c = c * motion_delta(motions[j]);
        if (j == i) c = c * iso2(eta(0), eta(1), eta(2));
      }
      return xyt(start * base_T_sensor * c * sensor_T_base);
    };
    Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
    for (std::size_t i = 1; i <= k; ++i) {
      Eigen::Matrix3d jac;
      const double h = 1e-6;
      for (int d = 0; d < 3; ++d) {
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        e(d) = h;
        Eigen::Vector3d diff = pose_with(i, e) - pose_with(i, -e);
        diff(2) = std::remainder(diff(2), 2 * M_PI);
        jac.col(d) = diff / (2 * h);
      }
      expected += jac * motion_cov(motions[i]) * jac.transpose();
    }
    Eigen::Matrix3d got;
    for (int i = 0; i < 9; ++i) got(i / 3, i % 3) = odo[k].cov[static_cast<std::size_t>(i)];
    EXPECT_GT(got(0, 0), 0.0) << k;
    EXPECT_LT((got - expected).norm(), 1e-6 * expected.norm()) << "scan " << k << "\ngot\n"
                                                               << got << "\nexpected\n"
                                                               << expected;
  }
}
