// sextant-odometry in lockstep replay: two runs are byte-identical; the published poses equal
// the analytic circle of constant wheel speeds; hostile inputs (a counter jump, a bad counter
// width, time going backwards, a garbled payload, NaN and spiking gyro samples) are counted as
// drops and leave every later output as the clean log's; no steady-state allocation;
// configuration errors name the parameter; on the simulator (wheel slip, a biased noisy gyro,
// 10 s standing still first) the gyro-fused odometry follows GROUND_TRUTH far closer than the
// wheels alone, also with a 3 % wrong track width.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <sextant/imu_rates_t.hpp>
#include <sextant/wheel_ticks_t.hpp>

#include "../icp_daemon/icp_daemon_test_support.hpp"
#include "sextant/odometry/odometry_pipeline.hpp"
#include "sextant/wheel_odometry/wheel_odometry.hpp"

using namespace icp_daemon_test;
namespace wo = sextant::wheel_odometry;

namespace {

const std::string kOdometry = SEXTANT_ODOMETRY_DAEMON;

// 10 s of a constant arc: ticks at 50 Hz (16-bit counters that wrap), gyro at 100 Hz with the
// wheels' yaw rate. `hostile` adds the bad samples.
struct SynthLog {
  std::vector<Event> events;
  std::int64_t dl = 60, dr = 90;  // counts per 20 ms
  int ticks = 500;
};

sextant::wheel_ticks_t ticks_msg(std::int64_t utime, std::int64_t l, std::int64_t r, int bits) {
  sextant::wheel_ticks_t m{};
  m.utime = utime;
  m.frame = "base_link";
  m.left = l;
  m.right = r;
  m.counter_bits = static_cast<std::int8_t>(bits);
  return m;
}
sextant::imu_rates_t imu_msg(std::int64_t utime, double yaw_rate) {
  sextant::imu_rates_t m{};
  m.utime = utime;
  m.frame = "imu_link";
  m.gyro[2] = yaw_rate;
  m.has_accel = true;
  m.accel[2] = 9.81;
  return m;
}

SynthLog make_log(bool hostile) {
  SynthLog s;
  const wo::WheelOdometryConfig cfg;  // the daemon's defaults
  const double mpc = 2.0 * std::numbers::pi * cfg.left_wheel_radius / cfg.ticks_per_revolution;
  const double yaw_rate = static_cast<double>(s.dr - s.dl) * mpc / cfg.track_width / 0.02;
  const std::int64_t t0 = 1'700'000'000'000'000;
  std::int64_t l = 65'000, r = 64'000;  // near the 16-bit wrap
  for (int k = 0; k < 2 * s.ticks; ++k) {
    const std::int64_t t = t0 + 10'000 * k;
    s.events.push_back({t, "IMU", encode(imu_msg(t, yaw_rate))});
    if (hostile && k % 97 == 13) {
      s.events.push_back({t + 1, "IMU", encode(imu_msg(t + 1, std::nan("")))});
      s.events.push_back({t + 2, "IMU", encode(imu_msg(t + 2, 1e6))});
    }
    if (k % 2 != 0) continue;
    s.events.push_back({t, "WHEEL_TICKS", encode(ticks_msg(t, l & 0xffff, r & 0xffff, 16))});
    if (hostile && k == 200) {  // a glitch, a bad width, a stale time, a garbled payload
      s.events.push_back(
          {t + 5, "WHEEL_TICKS", encode(ticks_msg(t + 5, (l + 20'000) & 0xffff, r & 0xffff, 16))});
      s.events.push_back({t + 6, "WHEEL_TICKS", encode(ticks_msg(t + 6, l, r, 4))});
      s.events.push_back({t + 7, "WHEEL_TICKS", encode(ticks_msg(t - 10, l, r, 16))});
      auto garbled = encode(ticks_msg(t + 8, l, r, 16));
      garbled.resize(garbled.size() - 3);
      s.events.push_back({t + 8, "WHEEL_TICKS", garbled});
    }
    l += s.dl;
    r += s.dr;
  }
  return s;
}

std::map<std::int64_t, sextant::odometry2d_t> by_utime(const std::vector<Event>& log) {
  std::map<std::int64_t, sextant::odometry2d_t> out;
  for (const auto& m : messages<sextant::odometry2d_t>(log, "ODOMETRY")) out[m.utime] = m;
  return out;
}

int run_odometry(const std::string& in, const std::string& out, const std::string& extra = "") {
  return run(kOdometry + " --replay_in " + in + " --replay_out " + out + " " + extra + " > " + out +
             ".txt 2>&1");
}

}  // namespace

TEST(OdometryDaemon, LockstepIsByteIdenticalAndFollowsTheAnalyticArc) {
  const SynthLog s = make_log(false);
  const std::string in = out_path("in.lcm"), a = out_path("a.lcm"), b = out_path("b.lcm");
  write_log(in, s.events);
  ASSERT_EQ(run_odometry(in, a), 0) << read_file(a + ".txt");
  ASSERT_EQ(run_odometry(in, b), 0) << read_file(b + ".txt");
  ASSERT_GT(read_file(a).size(), 10000u);
  EXPECT_TRUE(read_file(a) == read_file(b)) << "lockstep outputs differ";

  const auto out = by_utime(read_log(a));
  ASSERT_EQ(out.size(), static_cast<std::size_t>(s.ticks));
  // Circle through the heading change th = (d_r - d_l) / b: x = R sin th, y = R (1 - cos th).
  const wo::WheelOdometryConfig cfg;
  const double mpc = 2.0 * std::numbers::pi * cfg.left_wheel_radius / cfg.ticks_per_revolution;
  const auto& last = out.rbegin()->second;
  const double n = s.ticks - 1;
  const double d_l = n * s.dl * mpc, d_r = n * s.dr * mpc;
  const double th = (d_r - d_l) / cfg.track_width, radius = 0.5 * (d_r + d_l) / th;
  EXPECT_NEAR(last.x, radius * std::sin(th), 1e-6);
  EXPECT_NEAR(last.y, radius * (1.0 - std::cos(th)), 1e-6);
  EXPECT_NEAR(std::remainder(last.theta - th, 2 * std::numbers::pi), 0.0, 1e-9);
  EXPECT_NEAR(last.v, 0.5 * (s.dl + s.dr) * mpc / 0.02, 1e-9);
  EXPECT_EQ(last.frame, "odom");
  EXPECT_EQ(last.child_frame, "base_link");
  EXPECT_GT(last.cov[0] + last.cov[4], 0.0);
  EXPECT_GT(last.cov[8], 0.0);
  // Covariance grows with the motion.
  const auto& mid = out.find(out.begin()->first + 5'000'000)->second;
  EXPECT_GT(last.cov[0] + last.cov[4], mid.cov[0] + mid.cov[4]);

  const auto st = last_status(read_log(a));
  EXPECT_EQ(st.steady_state_allocations, 0) << st.detail;
  EXPECT_NE(st.detail.find("steps=499 "), std::string::npos) << st.detail;
  EXPECT_NE(st.detail.find("steps_with_gyro=499 "), std::string::npos) << st.detail;
}

TEST(OdometryDaemon, HostileSamplesAreCountedAndNeverChangeLaterOutput) {
  const std::string clean_in = out_path("clean.lcm"), dirty_in = out_path("dirty.lcm");
  write_log(clean_in, make_log(false).events);
  write_log(dirty_in, make_log(true).events);
  const std::string clean_out = out_path("clean_out.lcm"), dirty_out = out_path("dirty_out.lcm");
  ASSERT_EQ(run_odometry(clean_in, clean_out), 0) << read_file(clean_out + ".txt");
  ASSERT_EQ(run_odometry(dirty_in, dirty_out), 0) << read_file(dirty_out + ".txt");
  const auto clean = by_utime(read_log(clean_out));
  const auto dirty = by_utime(read_log(dirty_out));
  ASSERT_EQ(clean.size(), dirty.size());  // every hostile sample dropped, nothing else
  for (const auto& [utime, c] : clean) {
    const auto it = dirty.find(utime);
    ASSERT_NE(it, dirty.end()) << utime;
    ASSERT_NEAR(it->second.x, c.x, 1e-9) << utime;
    ASSERT_NEAR(it->second.y, c.y, 1e-9) << utime;
    ASSERT_NEAR(it->second.theta, c.theta, 1e-12) << utime;
  }
  const auto st = last_status(read_log(dirty_out));
  bool saw_ticks = false, saw_imu = false;
  for (const auto& ch : st.channels) {
    if (ch.channel == "WHEEL_TICKS") {
      saw_ticks = true;
      EXPECT_EQ(ch.dropped, 4);  // jump, width, time, garbled
      EXPECT_EQ(ch.decode_errors, 1);
    }
    if (ch.channel == "IMU") {
      saw_imu = true;
      EXPECT_EQ(ch.dropped, 2 * 11);  // k % 97 == 13 for k < 1000: 11 times NaN + spike
    }
  }
  EXPECT_TRUE(saw_ticks && saw_imu);
  EXPECT_NE(st.detail.find("rejected_jump=1 "), std::string::npos) << st.detail;
  EXPECT_NE(st.detail.find("rejected_counter=1 "), std::string::npos) << st.detail;
  EXPECT_NE(st.detail.find("rejected_time=1 "), std::string::npos) << st.detail;
  EXPECT_NE(st.detail.find("gyro_rejected_nonfinite=11 "), std::string::npos) << st.detail;
  EXPECT_NE(st.detail.find("gyro_rejected_spike=11 "), std::string::npos) << st.detail;
  EXPECT_EQ(st.steady_state_allocations, 0) << st.detail;
}

// The daemon's output equals the core driven directly on the same messages (conversion only).
TEST(OdometryDaemon, OutputEqualsTheCoreDrivenDirectly) {
  const SynthLog s = make_log(true);
  const std::string in = out_path("in.lcm"), out = out_path("out.lcm");
  write_log(in, s.events);
  ASSERT_EQ(run_odometry(in, out), 0) << read_file(out + ".txt");
  const auto published = messages<sextant::odometry2d_t>(read_log(out), "ODOMETRY");
  wo::WheelOdometry core{wo::WheelOdometryConfig{}};
  std::size_t k = 0;
  for (const Event& e : s.events) {
    if (e.channel == "IMU") {
      sextant::imu_rates_t m;
      if (decode(e, m)) (void)core.add_gyro(m.utime, m.gyro[2]);
      continue;
    }
    sextant::wheel_ticks_t m;
    if (!decode(e, m)) continue;
    const auto r = core.step_ticks(m.utime, m.left, m.right, m.counter_bits);  // kHeld: no output
    if (r != wo::TickResult::kIntegrated && r != wo::TickResult::kInitialized &&
        r != wo::TickResult::kReanchored)
      continue;
    ASSERT_LT(k, published.size());
    sextant::odometry2d_t expect{};
    sextant::odometry::to_message(core.state(), expect);
    const auto& p = published[k++];
    ASSERT_EQ(p.utime, expect.utime);
    ASSERT_EQ(p.x, expect.x);
    ASSERT_EQ(p.theta, expect.theta);
    for (int i = 0; i < 9; ++i) ASSERT_EQ(p.cov[i], expect.cov[i]) << i;
  }
  EXPECT_EQ(k, published.size());
}

TEST(OdometryDaemon, ConfigurationErrorsNameTheParameter) {
  const std::string out = out_path("cfg");
  EXPECT_EQ(run(kOdometry + " --track-width 0 --replay_in /dev/null > " + out + " 2>&1"), 2);
  EXPECT_NE(read_file(out).find("track-width"), std::string::npos) << read_file(out);
  EXPECT_EQ(run(kOdometry + " --odom-out WHEEL_TICKS --replay_in /dev/null > " + out + " 2>&1"), 2);
  EXPECT_NE(read_file(out).find("odom-out"), std::string::npos) << read_file(out);
  EXPECT_EQ(run(kOdometry + " --help > " + out + " 2>&1"), 0);
  EXPECT_NE(read_file(out).find("--ticks-per-revolution"), std::string::npos);
}

namespace {

struct Drift {
  double max_error = 0.0, end_error = 0.0, end_heading = 0.0;
  std::size_t poses = 0;
};

// ODOMETRY of `out` against GROUND_TRUTH of `in` at the same utimes, both relative to their
// first common pose.
Drift drift(const std::string& in, const std::string& out) {
  std::map<std::int64_t, Eigen::Isometry2d> truth;
  for (const auto& p : messages<sextant::pose2d_t>(read_log(in), "GROUND_TRUTH"))
    truth[p.utime] = iso2(p.x, p.y, p.theta);
  Drift d;
  bool first = true;
  Eigen::Isometry2d t0inv, e0inv;
  for (const auto& o : messages<sextant::odometry2d_t>(read_log(out), "ODOMETRY")) {
    const auto t = truth.find(o.utime);
    if (t == truth.end()) continue;
    const Eigen::Isometry2d e = iso2(o.x, o.y, o.theta);
    if (first) {
      t0inv = t->second.inverse();
      e0inv = e.inverse();
      first = false;
    }
    const Eigen::Isometry2d err = (t0inv * t->second).inverse() * (e0inv * e);
    d.max_error = std::max(d.max_error, err.translation().norm());
    d.end_error = err.translation().norm();
    d.end_heading = std::abs(yaw_of(err));
    ++d.poses;
  }
  return d;
}

}  // namespace

TEST(OdometryDaemon, GyroFusionOnTheSimulatorBeatsTheWheelsAlone) {
  const std::string sim = std::string(SEXTANT_SIM_EXE);
  const std::string in = out_path("sim.lcm");
  ASSERT_EQ(run(sim + " --out " + in +
                " --wheel-ticks --gyro --start-still 10 --beams 8 --quiet > " + in + ".txt 2>&1"),
            0)
      << read_file(in + ".txt");
  struct Case {
    const char* name;
    std::string options;
    Drift d;
  } cases[] = {{"fused", "", {}},
               {"wheels", "--use-imu false", {}},
               {"fused, track 0.34", "--track-width 0.34", {}},
               {"wheels, track 0.34", "--use-imu false --track-width 0.34", {}}};
  for (auto& c : cases) {
    const std::string out = out_path(std::string("out_") + std::to_string(&c - cases) + ".lcm");
    ASSERT_EQ(run_odometry(in, out, c.options), 0) << read_file(out + ".txt");
    c.d = drift(in, out);
    std::printf("sim lap, %s: max %.3f m, end %.3f m, heading %.4f rad (%zu poses)\n", c.name,
                c.d.max_error, c.d.end_error, c.d.end_heading, c.d.poses);
    EXPECT_GT(c.d.poses, 12000u);
  }
  // Stated in daemons/odometry/README.md (measured: 0.37 vs 4.30 m, 0.55 vs 5.79 m).
  EXPECT_LT(cases[0].d.max_error, 0.25 * cases[1].d.max_error);
  EXPECT_LT(cases[2].d.max_error, 0.25 * cases[3].d.max_error);
  EXPECT_LT(cases[0].d.max_error, 0.6);
  EXPECT_LT(cases[2].d.max_error, 0.8);
}
