// icp-odometry daemon building blocks: odometry interpolation against analytic values, scan
// conversion against a direct per-beam computation, and the message filling.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/icp_odometry/odometry_buffer.hpp"
#include "sextant/icp_odometry/registration_message.hpp"
#include "sextant/icp_odometry/scan_points.hpp"

namespace io = sextant::icp_odometry;

TEST(IcpDaemonUnits, OdometryBufferInterpolatesExtrapolatesAndRejects) {
  io::OdometryBuffer b(4);
  io::StampedPose2 out;
  EXPECT_EQ(b.at(0, 10, out), io::OdometryLookup::kEmpty);
  ASSERT_TRUE(b.push({100, 0.0, 0.0, 3.0}));
  EXPECT_EQ(b.at(150, 1000, out), io::OdometryLookup::kTooNew);  // one sample: no extrapolation
  ASSERT_TRUE(b.push({200, 1.0, 2.0, -3.0}));                    // crosses +-pi
  EXPECT_FALSE(b.push({200, 5.0, 0.0, 0.0}));                    // not after the newest
  EXPECT_FALSE(b.push({300, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}));
  ASSERT_EQ(b.at(150, 0, out), io::OdometryLookup::kOk);
  EXPECT_DOUBLE_EQ(out.x, 0.5);
  EXPECT_DOUBLE_EQ(out.y, 1.0);
  // Shorter arc: 3 -> -3 goes through pi (2 pi - 6 = 0.283 rad), so the midpoint is at pi.
  EXPECT_NEAR(std::abs(out.theta), std::numbers::pi, 1e-12);
  // Extrapolation from the newest two samples, within the limit only.
  ASSERT_EQ(b.at(250, 50, out), io::OdometryLookup::kOk);
  EXPECT_DOUBLE_EQ(out.x, 1.5);
  EXPECT_DOUBLE_EQ(out.y, 3.0);
  EXPECT_EQ(b.at(251, 50, out), io::OdometryLookup::kTooNew);
  EXPECT_EQ(b.at(99, 50, out), io::OdometryLookup::kTooOld);
  for (int i = 3; i < 10; ++i) ASSERT_TRUE(b.push({i * 100, 1.0 * i, 0.0, 0.1 * i}));
  EXPECT_EQ(b.size(), 4u);
  ASSERT_EQ(b.at(725, 0, out), io::OdometryLookup::kOk);
  EXPECT_NEAR(out.x, 7.25, 1e-12);
  EXPECT_NEAR(out.theta, 0.725, 1e-12);
  EXPECT_EQ(b.at(500, 0, out), io::OdometryLookup::kTooOld);  // ring kept the newest 4
  // Lookups and pushes do not allocate.
  sextant::AllocationScope scope;
  for (int i = 10; i < 100; ++i) {
    (void)b.push({i * 100, 1.0 * i, 0.0, 0.0});
    (void)b.at(i * 100 - 50, 0, out);
  }
  EXPECT_EQ(scope.count(), 0u);
}

// Bunched stamps (intel.clf: ODOM records 0.1 ms apart, 2 cm of motion apart): extrapolating from
// the newest two samples multiplies that motion by the extrapolation time over 0.1 ms; with a
// minimum baseline the velocity comes from a sample at least that much older.
TEST(IcpDaemonUnits, OdometryExtrapolationUsesAMinimumBaseline) {
  const io::StampedPose2 s0{0, 0.0, 0.0, 0.0}, s1{100000, 0.10, 0.0, 0.0},
      s2{100100, 0.12, 0.0, 0.0};
  io::StampedPose2 out;
  io::OdometryBuffer newest_two(8, 0);
  for (const auto& s : {s0, s1, s2}) ASSERT_TRUE(newest_two.push(s));
  ASSERT_EQ(newest_two.at(150000, 100000, out), io::OdometryLookup::kOk);
  EXPECT_NEAR(out.x, 0.10 + (150000.0 - 100000.0) / 100.0 * 0.02,
              1e-9);  // 10.1 m: the failure mode
  io::OdometryBuffer b(8, 50000);
  for (const auto& s : {s0, s1, s2}) ASSERT_TRUE(b.push(s));
  ASSERT_EQ(b.at(150000, 100000, out), io::OdometryLookup::kOk);
  EXPECT_NEAR(out.x, 0.12 * 150000.0 / 100100.0, 1e-12);  // from s0 and s2
  // Interpolation inside the burst is unaffected.
  ASSERT_EQ(b.at(100050, 0, out), io::OdometryLookup::kOk);
  EXPECT_NEAR(out.x, 0.11, 1e-12);
  // Only samples closer than the baseline: no extrapolation.
  io::OdometryBuffer c(8, 50000);
  ASSERT_TRUE(c.push(s1));
  ASSERT_TRUE(c.push(s2));
  EXPECT_EQ(c.at(150000, 100000, out), io::OdometryLookup::kTooNew);
  EXPECT_EQ(c.at(100100, 100000, out),
            io::OdometryLookup::kOk);  // exactly the newest: no extrapolation
  EXPECT_EQ(out.x, 0.12);
}

TEST(IcpDaemonUnits, LaserScanConversionCountsBadBeamsAndDecimates) {
  sextant::laser_scan_t s{};
  s.angle_min = -1.5f;
  s.angle_increment = 0.01f;
  s.range_min = 0.1f;
  s.range_max = 20.0f;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> r(0.2f, 19.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  std::size_t expect_valid = 0, expect_invalid = 0, expect_max = 0;
  for (int i = 0; i < 300; ++i) {
    float v = r(rng);
    switch (i % 10) {
      case 1:
        v = nan;
        ++expect_invalid;
        break;
      case 2:
        v = inf;
        ++expect_invalid;
        break;  // bounded sensor: +Inf is garbage
      case 3:
        v = -1.0f;
        ++expect_invalid;
        break;
      case 4:
        v = 0.05f;
        ++expect_invalid;
        break;  // below range_min
      case 5:
        v = 20.0f;
        ++expect_max;
        break;  // max-range reading
      default:
        ++expect_valid;
    }
    s.ranges.push_back(v);
  }
  s.nranges = static_cast<std::int32_t>(s.ranges.size());
  ASSERT_TRUE(io::laser_scan_header_ok(s));
  std::vector<Eigen::Vector2d> buf(400);
  auto c = io::laser_scan_to_points(s, buf);
  EXPECT_EQ(c.points, expect_valid);
  EXPECT_EQ(c.invalid, expect_invalid);
  EXPECT_EQ(c.max_range, expect_max);
  EXPECT_EQ(c.decimated, 0u);
  // Oracle: the same beams, one by one.
  std::size_t k = 0;
  for (int i = 0; i < 300; ++i) {
    const float v = s.ranges[static_cast<std::size_t>(i)];
    if (!(std::isfinite(v) && v >= 0.1f && v < 20.0f)) continue;
    const double a = -1.5 + i * static_cast<double>(0.01f);
    ASSERT_NEAR(buf[k].x(), v * std::cos(a), 1e-9);
    ASSERT_NEAR(buf[k].y(), v * std::sin(a), 1e-9);
    ++k;
  }
  // A buffer smaller than the usable beams: a uniform stride, the rest counted.
  std::vector<Eigen::Vector2d> small(50);
  c = io::laser_scan_to_points(s, small);
  EXPECT_EQ(c.points, 50u);
  EXPECT_EQ(c.points + c.decimated, expect_valid);
  // A reused message after an empty scan keeps stale ranges beyond nranges: they are not read.
  sextant::laser_scan_t stale = s;
  stale.nranges = 0;
  ASSERT_TRUE(io::laser_scan_header_ok(stale));
  c = io::laser_scan_to_points(stale, buf);
  EXPECT_EQ(c.points + c.invalid + c.max_range, 0u);
  // Geometry that cannot be used.
  for (auto bad :
       {+[](sextant::laser_scan_t& m) { m.angle_increment = 0.0f; },
        +[](sextant::laser_scan_t& m) { m.angle_min = std::numeric_limits<float>::quiet_NaN(); },
        +[](sextant::laser_scan_t& m) { m.range_max = -1.0f; },
        +[](sextant::laser_scan_t& m) { m.nranges = 301; }}) {
    sextant::laser_scan_t m = s;
    bad(m);
    EXPECT_FALSE(io::laser_scan_header_ok(m));
  }
}

TEST(IcpDaemonUnits, PointCloudConversionSkipsNonFinite) {
  sextant::point_cloud_t pc{};
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < 100; ++i)
    pc.points.push_back({static_cast<float>(i), i % 7 == 0 ? nan : 1.0f, 2.0f});
  pc.npoints = 100;
  std::vector<Eigen::Vector3d> buf(200);
  const auto c = io::point_cloud_to_points(pc, buf);
  EXPECT_EQ(c.invalid, 15u);  // i = 0, 7, ..., 98
  EXPECT_EQ(c.points, 85u);
  EXPECT_EQ(buf[0], Eigen::Vector3d(1, 1, 2));
}

TEST(IcpDaemonUnits, RegistrationMessageCarriesMotionAndCovariance) {
  namespace lo = sextant::lidar_odometry;
  lo::OdometryResult<2> r;
  r.status = lo::OdometryStatus::kRegistered;
  r.delta.linear() = Eigen::Rotation2Dd(0.3).toRotationMatrix();
  r.delta.translation() = Eigen::Vector2d(0.5, -0.2);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.covariance(i, j) = 1 + i * 3 + j;
  r.iterations = 7;
  r.scan_points = 123;
  r.inlier_ratio = 0.9;
  sextant::scan_registration_t m{};
  const auto src = io::motion_source(r.status, false, true);
  EXPECT_EQ(src, sextant::scan_registration_t::SOURCE_ICP);
  io::fill_registration(r, src, 20, 10, m);
  EXPECT_EQ(m.dimension, 2);
  EXPECT_EQ(m.translation[0], 0.5);
  EXPECT_EQ(m.translation[1], -0.2);
  EXPECT_NEAR(2.0 * std::atan2(m.orientation[3], m.orientation[0]), 0.3, 1e-12);
  EXPECT_EQ(m.cov[0 * 6 + 5], 3.0);  // (x, yaw)
  EXPECT_EQ(m.cov[5 * 6 + 5], 9.0);  // (yaw, yaw)
  EXPECT_EQ(m.cov[2 * 6 + 2], 0.0);  // z unused in 2D
  EXPECT_EQ(m.iterations, 7);
  EXPECT_EQ(m.points, 123);
  EXPECT_EQ(io::motion_source(lo::OdometryStatus::kFallback, false, true),
            sextant::scan_registration_t::SOURCE_WHEEL_ODOMETRY);
  EXPECT_EQ(io::motion_source(lo::OdometryStatus::kEmptyScan, false, false),
            sextant::scan_registration_t::SOURCE_CONSTANT_VELOCITY);
  EXPECT_EQ(io::motion_source(lo::OdometryStatus::kInitialized, true, false),
            sextant::scan_registration_t::SOURCE_NONE);
  io::fill_registration(r, sextant::scan_registration_t::SOURCE_WHEEL_ODOMETRY, 20, 10, m);
  EXPECT_EQ(m.iterations, 0);  // a fallback ran no accepted ICP
}
