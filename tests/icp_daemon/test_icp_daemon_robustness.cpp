// icp-odometry fails soft: scans that cannot register fall back to the wheel-odometry guess (or
// constant velocity) and say so; bad and garbled input is counted, never a crash.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "icp_daemon_test_support.hpp"
#include "sextant/lidar_odometry/odometry_fusion.hpp"

using namespace icp_daemon_test;

namespace {
// Count in the status detail, e.g. detail_count(d, "fallbacks").
long detail_count(const std::string& d, const std::string& key) {
  const auto p = d.find(key + "=");
  return p == std::string::npos ? -1 : std::stol(d.substr(p + key.size() + 1));
}

// The simulator log with scans [k0, k1) reduced to 3 valid beams (the rest NaN).
std::vector<Event> blind_scans(const std::vector<Event>& log, std::size_t k0, std::size_t k1) {
  std::vector<Event> out;
  std::size_t k = 0;
  for (const Event& e : log) {
    Event c = e;
    if (e.channel == "LIDAR_FRONT") {
      if (k >= k0 && k < k1) {
        sextant::laser_scan_t s;
        EXPECT_TRUE(decode(e, s));
        for (std::size_t i = 3; i < s.ranges.size(); ++i)
          s.ranges[i] = std::numeric_limits<float>::quiet_NaN();
        c.data = encode(s);
      }
      ++k;
    }
    out.push_back(std::move(c));
  }
  return out;
}
}  // namespace

TEST(IcpDaemonRobustness, ScansWithAlmostNoValidBeamsFallBackToWheelOdometry) {
  if (!std::filesystem::exists(kDaemon) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kDaemon << " or " << kSim;
  const auto sim = read_log(make_sim_log(20.0));
  const std::string in = out_path("blind.lcm"), out = out_path("out.lcm"), cv = out_path("cv.lcm");
  write_log(in, blind_scans(sim, 100, 110));
  ASSERT_EQ(run_daemon(in, out, "--status_period 0.2"), 0) << read_file(out + ".txt");
  const auto output = read_log(out);
  const auto motions = messages<sextant::scan_registration_t>(output, "ICP_MOTION");
  std::map<std::int64_t, Eigen::Isometry2d> odom_at;
  for (const auto& o : messages<sextant::odometry2d_t>(sim, "ODOMETRY"))
    odom_at[o.utime] = iso2(o.x, o.y, o.theta);
  const std::size_t n_scans = messages<sextant::laser_scan_t>(sim, "LIDAR_FRONT").size();
  ASSERT_GT(n_scans, 150u);
  ASSERT_EQ(motions.size(), n_scans);
  for (std::size_t k = 1; k < motions.size(); ++k) {
    const bool blind = k >= 100 && k < 110;
    ASSERT_EQ(motions[k].source, blind ? sextant::scan_registration_t::SOURCE_WHEEL_ODOMETRY
                                       : sextant::scan_registration_t::SOURCE_ICP)
        << k;
    if (!blind) continue;
    // The fallback motion is the wheel-odometry delta between the two scan times.
    const Eigen::Isometry2d d =
        odom_at[motions[k].reference_utime].inverse() * odom_at[motions[k].utime];
    EXPECT_NEAR(motions[k].translation[0], d.translation().x(), 1e-9);
    EXPECT_NEAR(motions[k].translation[1], d.translation().y(), 1e-9);
    EXPECT_EQ(motions[k].iterations, 0);
    // Its covariance is the wheel model's (the core's defaults, sensor at the base origin).
    const sextant::lidar_odometry::LidarOdometryConfig core;
    const Eigen::Matrix3d w =
        core.covariance_scale * sextant::lidar_odometry::wheel_covariance<2>(d, core);
    EXPECT_NEAR(motions[k].cov[0], w(0, 0), 1e-12 * w(0, 0));
    EXPECT_NEAR(motions[k].cov[35], w(2, 2), 1e-12 * w(2, 2));
  }
  // The status said DEGRADED while falling back, and RUNNING again afterwards.
  bool degraded = false;
  for (const auto& st : messages<sextant::daemon_status_t>(output, "SEXTANT_STATUS")) {
    if (st.state == sextant::daemon_status_t::STATE_DEGRADED) {
      degraded = true;
      EXPECT_NE(st.detail.find("last=fallback_wheel_odometry"), std::string::npos) << st.detail;
    }
  }
  EXPECT_TRUE(degraded);
  const auto st = last_status(output);
  EXPECT_EQ(detail_count(st.detail, "fallbacks"), 10) << st.detail;
  EXPECT_EQ(detail_count(st.detail, "invalid_points"), 10 * (360 - 3)) << st.detail;
  EXPECT_NE(st.detail.find("last=registered"), std::string::npos) << st.detail;

  // Without odometry the fallback is constant velocity.
  ASSERT_EQ(run_daemon(in, cv, "--use_odometry=false"), 0) << read_file(cv + ".txt");
  const auto cvm = messages<sextant::scan_registration_t>(read_log(cv), "ICP_MOTION");
  ASSERT_EQ(cvm.size(), n_scans);
  for (std::size_t k = 100; k < 110; ++k)
    EXPECT_EQ(cvm[k].source, sextant::scan_registration_t::SOURCE_CONSTANT_VELOCITY) << k;
}

TEST(IcpDaemonRobustness, BadInputIsCountedNeverACrash) {
  if (!std::filesystem::exists(kDaemon)) GTEST_SKIP() << "missing " << kDaemon;
  // A 6 m x 4 m box seen from a robot moving 2 cm per scan, plus every kind of bad input.
  auto box_scan = [](std::int64_t t, double x) {
    sextant::laser_scan_t s{};
    s.utime = t;
    s.frame = "laser_front";
    s.angle_min = static_cast<float>(-M_PI);
    s.angle_increment = static_cast<float>(2 * M_PI / 360);
    s.range_min = 0.05f;
    s.range_max = 30.0f;
    for (int i = 0; i < 360; ++i) {
      const double a = s.angle_min + i * static_cast<double>(s.angle_increment), dx = std::cos(a),
                   dy = std::sin(a);
      double r = 1e9;
      if (dx > 1e-9) r = std::min(r, (6.0 - x) / dx);
      if (dx < -1e-9) r = std::min(r, (0.0 - x) / dx);
      if (dy > 1e-9) r = std::min(r, (4.0 - 2.0) / dy);
      if (dy < -1e-9) r = std::min(r, (0.0 - 2.0) / dy);
      s.ranges.push_back(static_cast<float>(r));
    }
    s.nranges = 360;
    s.nintensities = 0;
    return s;
  };
  std::vector<Event> ev;
  std::mt19937_64 rng(5);
  std::int64_t t = 1'000'000;
  const float nan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  for (int k = 0; k < 60; ++k, t += 100'000) {
    sextant::odometry2d_t o{};
    o.utime = t;
    o.frame = "odom";
    o.child_frame = "base_link";
    o.x = 2.0 + 0.02 * k;
    o.y = 2.0;
    ev.push_back({t, "ODOMETRY", encode(o)});
    sextant::laser_scan_t s = box_scan(t, 2.0 + 0.02 * k);
    if (k % 5 == 1) {  // some NaN / Inf / negative ranges among good ones
      s.ranges[10] = nan;
      s.ranges[20] = -inf;
      s.ranges[30] = -3.0f;
    }
    ev.push_back({t, "LIDAR_FRONT", encode(s)});
    if (k == 20) {  // empty scan, unusable geometry, time going backwards
      sextant::laser_scan_t e = box_scan(t + 10, 0.0);
      e.ranges.clear();
      e.nranges = 0;
      ev.push_back({t + 10, "LIDAR_FRONT", encode(e)});
      sextant::laser_scan_t g = box_scan(t + 20, 2.4);
      g.angle_increment = nan;
      ev.push_back({t + 20, "LIDAR_FRONT", encode(g)});
      ev.push_back({t + 30, "LIDAR_FRONT", encode(box_scan(t - 50'000, 2.4))});
      o.utime = t - 1;  // odometry going backwards, then NaN odometry
      ev.push_back({t + 30, "ODOMETRY", encode(o)});
      o.utime = t + 40;
      o.x = nan;
      ev.push_back({t + 40, "ODOMETRY", encode(o)});
    }
    if (k == 30) {  // garbled payloads: truncated, flipped count bytes, random bytes
      auto good = encode(box_scan(t + 10, 2.6));
      auto trunc = good;
      trunc.resize(trunc.size() / 2);
      ev.push_back({t + 10, "LIDAR_FRONT", trunc});
      auto flip = good;
      // nranges sits after fingerprint 8, utime 8, frame 4 + 12, four floats 16: bytes 48..51.
      for (std::size_t i = 48; i < 52; ++i) flip[i] ^= 0xff;
      ev.push_back({t + 11, "LIDAR_FRONT", flip});
      std::vector<std::uint8_t> noise(500);
      for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
      ev.push_back({t + 12, "LIDAR_FRONT", noise});
      ev.push_back({t + 13, "ODOMETRY", noise});
    }
  }
  const std::string in = out_path("bad.lcm"), out = out_path("out.lcm");
  write_log(in, ev);
  ASSERT_EQ(run_daemon(in, out), 0) << read_file(out + ".txt");
  const auto output = read_log(out);
  const auto st = last_status(output);
  EXPECT_EQ(detail_count(st.detail, "bad_scan"), 1) << st.detail;
  EXPECT_EQ(detail_count(st.detail, "time_backwards"), 1) << st.detail;
  EXPECT_EQ(detail_count(st.detail, "empty"), 1) << st.detail;
  EXPECT_EQ(detail_count(st.detail, "bad_odom"), 2) << st.detail;
  EXPECT_EQ(detail_count(st.detail, "invalid_points"), 12 * 3) << st.detail;
  ASSERT_GE(st.nchannels, 2);
  long decode_errors = 0;
  for (const auto& c : st.channels) decode_errors += c.decode_errors;
  EXPECT_GE(decode_errors, 3) << "garbled payloads counted as decode errors";
  // Every accepted scan produced a motion (60 good + the empty one); the box registers.
  const auto motions = messages<sextant::scan_registration_t>(output, "ICP_MOTION");
  EXPECT_EQ(motions.size(), 61u);
  std::size_t icp = 0;
  for (const auto& m : motions) {
    icp += m.source == sextant::scan_registration_t::SOURCE_ICP ? 1 : 0;
    ASSERT_TRUE(std::isfinite(m.translation[0]) && std::isfinite(m.translation[1]));
  }
  EXPECT_GE(icp, 55u);
  const auto poses = messages<sextant::pose2d_t>(output, "ICP_POSE");
  ASSERT_FALSE(poses.empty());
  EXPECT_NEAR(poses.back().x, 2.0 + 0.02 * 59, 0.02);  // anchored at the first odometry pose
  EXPECT_NEAR(poses.back().y, 2.0, 0.02);
}
