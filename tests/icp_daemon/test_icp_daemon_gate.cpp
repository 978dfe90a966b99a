// icp-odometry's odometry plausibility gate: units against hand-computed bounds, and lockstep
// runs in which absurd odometry samples (x = 1e30, a jump of 50 m, a 3 rad heading flip) leave
// every ICP_POSE exactly as the clean log's, counted in the status; a persistent jump is
// re-anchored.
#include <gtest/gtest.h>

#include <cmath>

#include "icp_daemon_test_support.hpp"
#include "sextant/icp_odometry/odometry_gate.hpp"

using namespace icp_daemon_test;
namespace io = sextant::icp_odometry;

namespace {
long detail_value(const std::string& detail, const std::string& key) {
  const auto at = detail.find(key + "=");
  if (at == std::string::npos) return -1;
  return std::stol(detail.substr(at + key.size() + 1));
}
}  // namespace

TEST(IcpDaemonGate, BoundsAndReanchoring) {
  io::OdometryGateConfig cfg;   // 3 m/s, 6 rad/s, min_dt 0.05 s
  cfg.max_acceleration = 10.0;  // off by default (jittery log stamps)
  io::OdometryGate g(cfg);
  EXPECT_EQ(g.check({0, 0.0, 0.0, 0.0}), io::GateVerdict::kAccepted);
  // 0.5 m/s at 10 Hz.
  EXPECT_EQ(g.check({100'000, 0.05, 0.0, 0.0}), io::GateVerdict::kAccepted);
  EXPECT_EQ(g.check({200'000, 0.10, 0.0, 0.0}), io::GateVerdict::kAccepted);
  // x = 1e30: rejected; the next normal sample is measured from the last accepted one.
  EXPECT_EQ(g.check({250'000, 1e30, 0.0, 0.0}), io::GateVerdict::kRejected);
  EXPECT_EQ(g.check({300'000, 0.15, 0.0, 0.0}), io::GateVerdict::kAccepted);
  // Speed bound: 3 m/s over 0.1 s = 0.3 m; 0.35 m is too far.
  EXPECT_EQ(g.check({400'000, 0.50, 0.0, 0.0}), io::GateVerdict::kRejected);
  EXPECT_EQ(g.check({400'002, 0.25, 0.0, 0.0}), io::GateVerdict::kAccepted);  // 1 m/s: ok
  {
    // Acceleration bound: 0.5 -> 2.9 m/s within 0.1 s is 24 m/s^2 (> 10), though 2.9 m/s is
    // below the speed bound.
    io::OdometryGate a(cfg);
    EXPECT_EQ(a.check({0, 0.0, 0.0, 0.0}), io::GateVerdict::kAccepted);
    EXPECT_EQ(a.check({100'000, 0.05, 0.0, 0.0}), io::GateVerdict::kAccepted);
    EXPECT_EQ(a.check({200'000, 0.34, 0.0, 0.0}), io::GateVerdict::kRejected);
    EXPECT_EQ(a.check({200'000 + 1, 0.10, 0.0, 0.0}), io::GateVerdict::kAccepted);
  }
  // Heading: 6 rad/s over 0.1 s = 0.6 rad.
  EXPECT_EQ(g.check({500'002, 0.35, 0.0, 0.7}), io::GateVerdict::kRejected);
  EXPECT_EQ(g.check({500'003, 0.35, 0.0, 0.5}), io::GateVerdict::kAccepted);
  // Bunched stamps: 2 cm within 0.1 ms is taken over min_dt (0.4 m/s), not 200 m/s.
  EXPECT_EQ(g.check({500'103, 0.37, 0.0, 0.5}), io::GateVerdict::kAccepted);
  // A jump that persists: rejected once, then the next sample confirms it.
  EXPECT_EQ(g.check({600'000, 50.37, 0.0, 0.5}), io::GateVerdict::kRejected);
  EXPECT_EQ(g.check({700'000, 50.41, 0.0, 0.5}), io::GateVerdict::kReanchored);
  EXPECT_EQ(g.check({800'000, 50.45, 0.0, 0.5}), io::GateVerdict::kAccepted);
  // Overflowing distances (hypot of 1e308) are rejected, not accepted as NaN.
  EXPECT_EQ(g.check({900'000, 1.7e308, -1.7e308, 0.5}), io::GateVerdict::kRejected);
  // With the default (no acceleration test) the hard start above passes.
  io::OdometryGate d{io::OdometryGateConfig{}};
  EXPECT_EQ(d.check({0, 0.0, 0.0, 0.0}), io::GateVerdict::kAccepted);
  EXPECT_EQ(d.check({100'000, 0.05, 0.0, 0.0}), io::GateVerdict::kAccepted);
  EXPECT_EQ(d.check({200'000, 0.34, 0.0, 0.0}), io::GateVerdict::kAccepted);
  EXPECT_EQ(d.check({300'000, 1e30, 0.0, 0.0}), io::GateVerdict::kRejected);
}

TEST(IcpDaemonGate, AbsurdOdometryNeverPoisonsIcpPose) {
  if (!std::filesystem::exists(kDaemon) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kDaemon << " or " << kSim;
  const std::string clean_in = make_sim_log(12.0);
  auto events = read_log(clean_in);
  // Between two real odometry samples: x = 1e30, then a 50 m jump, then a heading flip.
  std::vector<Event> dirty;
  int odom_seen = 0, injected = 0;
  for (const Event& e : events) {
    dirty.push_back(e);
    if (e.channel != "ODOMETRY") continue;
    sextant::odometry2d_t o;
    ASSERT_TRUE(decode(e, o));
    ++odom_seen;
    if (odom_seen == 100 || odom_seen == 250 || odom_seen == 400) {
      sextant::odometry2d_t bad = o;
      bad.utime += 5'000;  // 5 ms later; the next real sample is 20 ms after o
      if (odom_seen == 100) bad.x = 1e30;
      if (odom_seen == 250) bad.y += 50.0;
      if (odom_seen == 400) bad.theta = std::remainder(bad.theta + 3.0, 2 * M_PI);
      dirty.push_back({e.timestamp + 5'000, "ODOMETRY", encode(bad)});
      ++injected;
    }
  }
  ASSERT_EQ(injected, 3);
  const std::string dirty_in = out_path("dirty.lcm");
  write_log(dirty_in, dirty);
  const std::string a = out_path("clean_out.lcm"), b = out_path("dirty_out.lcm");
  ASSERT_EQ(run_daemon(clean_in, a), 0) << read_file(a + ".txt");
  ASSERT_EQ(run_daemon(dirty_in, b), 0) << read_file(b + ".txt");
  const auto clean = messages<sextant::pose2d_t>(read_log(a), "ICP_POSE");
  const auto poisoned = messages<sextant::pose2d_t>(read_log(b), "ICP_POSE");
  ASSERT_EQ(clean.size(), poisoned.size());
  ASSERT_GT(clean.size(), 100u);
  for (std::size_t k = 0; k < clean.size(); ++k) {
    ASSERT_EQ(poisoned[k].utime, clean[k].utime) << k;
    ASSERT_EQ(poisoned[k].x, clean[k].x) << k;
    ASSERT_EQ(poisoned[k].y, clean[k].y) << k;
    ASSERT_EQ(poisoned[k].theta, clean[k].theta) << k;
  }
  const auto st = last_status(read_log(b));
  EXPECT_EQ(detail_value(st.detail, "odom_implausible"), 3) << st.detail;
  EXPECT_EQ(detail_value(st.detail, "odom_reanchors"), 0) << st.detail;
  EXPECT_EQ(detail_value(last_status(read_log(a)).detail, "odom_implausible"), 0);
  for (const auto& c : st.channels)
    if (c.channel == "ODOMETRY") {
      EXPECT_EQ(c.dropped, 3);
    }
}

// The odometry restarts from zero for good (a driver restart): after one rejected sample the
// gate re-anchors, no guess spans the jump, and ICP_POSE keeps following the clean run.
TEST(IcpDaemonGate, APersistentOdometryResetIsReanchored) {
  if (!std::filesystem::exists(kDaemon) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kDaemon << " or " << kSim;
  const std::string clean_in = make_sim_log(12.0);
  auto events = read_log(clean_in);
  std::vector<Event> reset;
  int odom_seen = 0;
  for (Event e : events) {
    if (e.channel == "ODOMETRY") {
      sextant::odometry2d_t o;
      ASSERT_TRUE(decode(e, o));
      if (++odom_seen >= 300) {  // the odometry jumps by -40 m in x and stays there
        o.x -= 40.0;
        e.data = encode(o);
      }
    }
    reset.push_back(e);
  }
  const std::string in = out_path("reset.lcm"), a = out_path("clean_out.lcm"),
                    b = out_path("reset_out.lcm");
  write_log(in, reset);
  ASSERT_EQ(run_daemon(clean_in, a), 0) << read_file(a + ".txt");
  ASSERT_EQ(run_daemon(in, b), 0) << read_file(b + ".txt");
  const auto clean = messages<sextant::pose2d_t>(read_log(a), "ICP_POSE");
  const auto after = messages<sextant::pose2d_t>(read_log(b), "ICP_POSE");
  ASSERT_EQ(clean.size(), after.size());
  double worst = 0;
  for (std::size_t k = 0; k < clean.size(); ++k)
    worst = std::max(worst, std::hypot(after[k].x - clean[k].x, after[k].y - clean[k].y));
  // The scans around the reset use the constant-velocity prediction instead of the wheel guess;
  // ICP registers them on this clean simulated building.
  EXPECT_LT(worst, 0.05);
  const auto st = last_status(read_log(b));
  EXPECT_EQ(detail_value(st.detail, "odom_implausible"), 1) << st.detail;
  EXPECT_EQ(detail_value(st.detail, "odom_reanchors"), 1) << st.detail;
}
