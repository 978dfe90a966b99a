// The localizer's odometry plausibility gate (sextant::localizer::OdometryGate) against analytic
// trajectories, and on the odometry of the real Radish logs (nothing of it may be rejected).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sextant/allocation_counter/allocation_counter.hpp>
#include <utility>
#include <vector>

#include "sextant/localizer/message_conversion.hpp"
#include "sextant/localizer/odometry_gate.hpp"
#include "sextant/trajectory_eval/radish_log.hpp"

namespace lz = sextant::localizer;
namespace pf = sextant::particle_filter;

namespace {
// 1 m/s along a circle of radius 2 m (0.5 rad/s), 50 Hz: sample k at k * 20 ms.
pf::Pose2 circle(int k) {
  const double t = 0.02 * k, a = 0.5 * t;
  return {2.0 * std::sin(a), 2.0 * (1.0 - std::cos(a)), pf::wrap_angle(a)};
}
std::int64_t utime(int k) { return 1'000'000 + 20'000 * static_cast<std::int64_t>(k); }
void expect_pose(const pf::Pose2& a, const pf::Pose2& b, double tol = 1e-9) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(pf::wrap_angle(a.theta - b.theta), 0.0, tol);
}
}  // namespace

TEST(OdometryGate, SmoothMotionPassesUnchangedWithoutAllocating) {
  lz::OdometryGate gate{lz::OdometryGateConfig{}};
  pf::Pose2 c;
  sextant::AllocationScope scope;
  for (int k = 0; k < 500; ++k) {
    ASSERT_EQ(gate.check(utime(k), circle(k), c), lz::GateResult::kAccepted) << k;
    ASSERT_EQ(c.x, circle(k).x);
    ASSERT_EQ(c.theta, circle(k).theta);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(gate.counters().accepted, 500u);
}

TEST(OdometryGate, OneSampleMovedBy3mIsRejectedAndTheNextContinues) {
  lz::OdometryGate gate{lz::OdometryGateConfig{}};
  pf::Pose2 c;
  for (int k = 0; k < 100; ++k) {
    pf::Pose2 p = circle(k);
    if (k == 50) p.x += 3.0;
    const lz::GateResult r = gate.check(utime(k), p, c);
    ASSERT_EQ(r, k == 50 ? lz::GateResult::kRejected : lz::GateResult::kAccepted) << k;
    if (k != 50) expect_pose(c, circle(k));
  }
  EXPECT_EQ(gate.counters().rejected, 1u);
  EXPECT_EQ(gate.counters().rebased, 0u);
}

TEST(OdometryGate, APersistentJumpIsRebasedSoTheFilterSeesNoMotionAcrossIt) {
  lz::OdometryGate gate{lz::OdometryGateConfig{}};
  const pf::Pose2 jump{3.0, -1.0, 1.0};  // the odometry frame moves at sample 50 (a reset)
  pf::Pose2 c;
  for (int k = 0; k < 120; ++k) {
    const pf::Pose2 p = k >= 50 ? pf::compose(jump, circle(k)) : circle(k);
    const lz::GateResult r = gate.check(utime(k), p, c);
    if (k == 50) {
      ASSERT_EQ(r, lz::GateResult::kRejected);
      continue;
    }
    ASSERT_EQ(r, k == 51 ? lz::GateResult::kRebased : lz::GateResult::kAccepted) << k;
    // Independent expectation: after the jump the motion from sample 49 continues as the motion
    // of the true path from sample 50 on (the step 49 -> 50 is lost).
    const pf::Pose2 want =
        k < 50 ? circle(k) : pf::compose(circle(49), pf::between(circle(50), circle(k)));
    expect_pose(c, want, 1e-9);
  }
  EXPECT_EQ(gate.counters().rejected, 1u);
  EXPECT_EQ(gate.counters().rebased, 1u);
}

TEST(OdometryGate, AbsurdValuesTurnsAndAccelerationsAreRejected) {
  pf::Pose2 c;
  {
    lz::OdometryGate gate{lz::OdometryGateConfig{}};
    ASSERT_EQ(gate.check(utime(0), circle(0), c), lz::GateResult::kAccepted);
    EXPECT_EQ(gate.check(utime(1), {1e300, 0.0, 0.0}, c), lz::GateResult::kRejected);
    EXPECT_EQ(gate.check(utime(2), {1e300, 0.0, 0.0}, c),
              lz::GateResult::kRejected);  // never a base
    EXPECT_EQ(gate.check(utime(3), {0.0, 0.0, 1e300}, c), lz::GateResult::kRejected);
    EXPECT_EQ(gate.counters().absurd, 3u);
    // A 2 rad turn in 20 ms (100 rad/s).
    EXPECT_EQ(gate.check(utime(4), {0.0, 0.0, 2.0}, c), lz::GateResult::kRejected);
    EXPECT_EQ(gate.check(utime(5), circle(5), c), lz::GateResult::kAccepted);
  }
  {
    // From rest, 0.5 m in 0.1 s: 5 m/s is within max_speed, but it needs 100 m/s^2. The bound
    // is min(5 * 0.1, 0 + 20 * 0.1^2 / 2) + 0.25 = 0.35 m; 0.2 s after the start it is 0.65 m.
    lz::OdometryGate gate{lz::OdometryGateConfig{}};
    ASSERT_EQ(gate.check(0, {0.0, 0.0, 0.0}, c), lz::GateResult::kAccepted);
    EXPECT_EQ(gate.check(100'000, {0.5, 0.0, 0.0}, c), lz::GateResult::kRejected);
    EXPECT_EQ(gate.check(200'000, {0.64, 0.0, 0.0}, c), lz::GateResult::kAccepted);
  }
  {
    // A position that froze for 1 s while the robot moved on at 0.5 m/s (MIT CSAIL's scan
    // odometry does this): the catch-up is bounded over the whole second, not the last 0.1 s.
    lz::OdometryGate gate{lz::OdometryGateConfig{}};
    ASSERT_EQ(gate.check(0, {0.0, 0.0, 0.0}, c), lz::GateResult::kAccepted);
    ASSERT_EQ(gate.check(100'000, {0.05, 0.0, 0.0}, c), lz::GateResult::kAccepted);
    for (int k = 2; k <= 10; ++k)
      ASSERT_EQ(gate.check(100'000 * k, {0.05, 0.0, 0.01 * k}, c), lz::GateResult::kAccepted);
    EXPECT_EQ(gate.check(1'100'000, {0.55, 0.0, 0.1}, c), lz::GateResult::kAccepted);
    // The same catch-up with a moving position in between is 0.45 m in 0.1 s after 0.005 m/s.
    lz::OdometryGate moving{lz::OdometryGateConfig{}};
    for (int k = 0; k <= 10; ++k)
      ASSERT_EQ(moving.check(100'000 * k, {0.0005 * k, 0.0, 0.0}, c), lz::GateResult::kAccepted);
    EXPECT_EQ(moving.check(1'100'000, {0.55, 0.0, 0.0}, c), lz::GateResult::kRejected);
  }
  {
    lz::OdometryGateConfig off;
    off.enabled = false;
    lz::OdometryGate gate{off};
    ASSERT_EQ(gate.check(0, {0.0, 0.0, 0.0}, c), lz::GateResult::kAccepted);
    EXPECT_EQ(gate.check(1, {5.0, 0.0, 0.0}, c), lz::GateResult::kAccepted);
  }
  lz::OdometryGateConfig bad;
  bad.max_speed = 0.0;
  EXPECT_NE(bad.validate().find("gate_max_speed"), std::string::npos);
  bad = {};
  bad.slack_xy = std::nan("");
  EXPECT_NE(bad.validate().find("gate_slack_xy"), std::string::npos);
}

// The defaults reject nothing of the real logs' odometry: Intel's ODOM records (stamps repaired,
// in time order) and the odometry stored on the scans of Intel, FR-079 and MIT CSAIL.
TEST(OdometryGate, RealRadishOdometryIsNeverRejected) {
  const std::string dir = std::string(SEXTANT_SHARED_DATA_DIR) + "/radish/";
  const std::pair<const char*, const char*> logs[] = {
      {"intel.clf.bz2", "intel-corrected.log.gz"},
      {"fr079.clf.bz2", "freiburg-079-corrected.log.gz"},
      {"mit-csail.clf.bz2", "csail-corrected.log.gz"}};
  for (const auto& [raw, corrected] : logs) {
    SCOPED_TRACE(raw);
    if (!std::filesystem::exists(dir + raw)) GTEST_SKIP() << "missing " << dir + raw;
    sextant::trajectory_eval::RadishRun run;
    ASSERT_EQ(sextant::trajectory_eval::load_radish_run(dir + raw, dir + corrected, run), "");
    for (const bool scans : {false, true}) {
      std::vector<std::pair<std::int64_t, pf::Pose2>> samples;
      if (scans) {
        for (const auto& s : run.raw.front_scans)
          samples.push_back({s.stamp.utime, {s.robot_pose.x, s.robot_pose.y, s.robot_pose.theta}});
      } else {
        for (const auto& o : run.raw.odometry)
          samples.push_back({o.stamp.utime, {o.pose.x, o.pose.y, o.pose.theta}});
      }
      std::stable_sort(samples.begin(), samples.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      lz::OdometryGate gate{lz::OdometryGateConfig{}};
      std::int64_t last = 0;
      std::size_t used = 0;
      pf::Pose2 c, prev;
      std::string first_rejected;
      for (const auto& [t, p] : samples) {
        if (used > 0 && t <= last) continue;  // the daemon drops these before the gate
        const auto before = gate.counters().rejected;
        (void)gate.check(t, p, c);
        if (gate.counters().rejected != before && first_rejected.empty()) {
          char b[200];
          std::snprintf(
              b, sizeof b,
              "first rejected: utime %lld, %.4f s after (%.3f %.3f %.3f): (%.3f %.3f %.3f)",
              static_cast<long long>(t), static_cast<double>(t - last) * 1e-6, prev.x, prev.y,
              prev.theta, p.x, p.y, p.theta);
          first_rejected = b;
        }
        prev = p;
        last = t;
        ++used;
      }
      std::printf("%s %s: %zu samples, rejected %llu\n", raw, scans ? "scan odometry" : "ODOM",
                  used, static_cast<unsigned long long>(gate.counters().rejected));
      EXPECT_EQ(gate.counters().rejected, 0u)
          << (scans ? "scan odometry; " : "ODOM; ") << first_rejected;
    }
  }
}

TEST(ScanGeometry, UnusableScansAreNamedAndUsableOnesPass) {
  sextant::laser_scan_t s{};
  s.nranges = 361;
  s.ranges.assign(361, 2.0f);
  s.angle_min = -1.5707964f;
  s.angle_increment = 0.0087266f;  // 0.5 deg: 180 deg in all
  s.range_max = 81.8f;
  EXPECT_EQ(lz::scan_geometry_problem(s), nullptr);
  s.angle_increment = -0.0174533f;  // 1 deg clockwise, 360 deg: still a sweep
  EXPECT_EQ(lz::scan_geometry_problem(s), nullptr);
  auto why = [&](auto change) {
    sextant::laser_scan_t b = s;
    change(b);
    const char* w = lz::scan_geometry_problem(b);
    return std::string(w ? w : "");
  };
  EXPECT_EQ(why([](auto& b) { b.angle_increment = 0.0f; }), "angle_increment is 0");
  EXPECT_EQ(why([](auto& b) { b.angle_increment = std::nanf(""); }),
            "angle_min/angle_increment not finite");
  EXPECT_EQ(why([](auto& b) { b.angle_min = 1e30f; }), "|angle_min| > 2 pi");
  EXPECT_EQ(why([](auto& b) { b.angle_increment = 0.1f; }),
            "field of view |angle_increment| (n - 1) > 2 pi");
  EXPECT_EQ(why([](auto& b) { b.range_min = -1.0f; }), "range_min not finite or < 0");
  EXPECT_EQ(why([](auto& b) { b.range_max = 0.0f; }), "range_max NaN or <= range_min");
  sextant::laser_scan_t one = s;
  one.nranges = 1;
  one.ranges.assign(1, 2.0f);
  one.angle_increment = 0.0f;  // a single beam needs no increment
  EXPECT_EQ(lz::scan_geometry_problem(one), nullptr);
}

TEST(MapToOdom, CorrectionComposedWithOdometryGivesTheMapPose) {
  const pf::Pose2 map_pose{3.0, -2.0, 2.5}, odom{-1.0, 4.0, -0.7};
  const pf::Pose2 c = lz::map_to_odom(map_pose, odom);
  expect_pose(pf::compose(c, odom), map_pose, 1e-12);
  // Written out: c = map_pose (+) odom^-1, so c.theta = 2.5 + 0.7.
  EXPECT_NEAR(c.theta, pf::wrap_angle(3.2), 1e-12);
}
