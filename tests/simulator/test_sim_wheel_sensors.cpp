// The simulator's wheel encoders and gyro: noise-free ticks integrated by the wheel-odometry
// core (an independent differential-drive implementation) follow GROUND_TRUTH; 16-bit counters
// wrap and still integrate; the gyro's mean error is the configured bias and its spread the
// configured noise density; both streams are off by default and seeded.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sextant/imu_rates_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/wheel_ticks_t.hpp>

#include "sextant/sim/floor_plan.hpp"
#include "sextant/sim/simulation.hpp"
#include "sextant/wheel_odometry/wheel_odometry.hpp"
#include "sim_test_support.hpp"

using namespace sextant;
using namespace sextant::sim;

namespace {

struct Result {
  sim_test::MemorySink sink;
  SimStats stats;
};

void simulate(const SimConfig& cfg, Result& r) {
  ASSERT_EQ(run_simulation(cfg, builtin_floor_plan(), builtin_waypoints(), r.sink, r.stats), "");
}

SimConfig exact(double seconds) {
  SimConfig c;
  c.duration = seconds;
  c.laps = 0;
  c.odom_noise = OdometryNoise{0, 0, 0, 0};
  c.lidar.beams = 8;
  c.encoders.enabled = true;
  c.encoders.variance_per_metre = 0.0;
  c.gyro.enabled = true;
  return c;
}

// Relative pose of b seen from a (x, y, theta).
Eigen::Vector3d relative(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::cos(a.z()), s = std::sin(a.z());
  const double dx = b.x() - a.x(), dy = b.y() - a.y();
  return {c * dx + s * dy, -s * dx + c * dy, std::remainder(b.z() - a.z(), 2 * M_PI)};
}

// Max distance between the ticks' odometry and the truth (both relative to their start).
double max_error(const SimConfig& cfg, const sim_test::MemorySink& sink, std::int64_t& steps) {
  wheel_odometry::WheelOdometryConfig oc;
  oc.ticks_per_revolution = cfg.encoders.ticks_per_revolution;
  oc.left_wheel_radius = cfg.encoders.left_wheel_radius;
  oc.right_wheel_radius = cfg.encoders.right_wheel_radius;
  oc.track_width = cfg.encoders.track_width;
  wheel_odometry::WheelOdometry odo(oc);
  std::map<std::int64_t, Eigen::Vector3d> truth;
  Eigen::Vector3d start(0, 0, 0);
  bool have_start = false;
  double worst = 0.0;
  for (const auto& e : sink.events) {
    if (e.channel == "GROUND_TRUTH") {
      pose2d_t p;
      EXPECT_TRUE(sim_test::decode(e, p));
      truth[p.utime] = {p.x, p.y, p.theta};
      if (!have_start) start = truth[p.utime];
      have_start = true;
    } else if (e.channel == "WHEEL_TICKS") {
      wheel_ticks_t t;
      EXPECT_TRUE(sim_test::decode(e, t));
      EXPECT_EQ(t.counter_bits, cfg.encoders.counter_bits);
      EXPECT_EQ(t.frame, "base_link");
      const auto r = odo.step_ticks(t.utime, t.left, t.right, t.counter_bits);
      // The unicycle changes speed instantly: such samples are held, then confirmed.
      if (r == wheel_odometry::TickResult::kHeld) continue;
      EXPECT_TRUE(r == wheel_odometry::TickResult::kIntegrated ||
                  r == wheel_odometry::TickResult::kInitialized);
      const auto it = truth.find(t.utime);  // truth at every odometry time = tick time here
      EXPECT_NE(it, truth.end());
      if (it == truth.end()) continue;
      const Eigen::Vector3d rel = relative(start, it->second);
      worst = std::max(worst, std::hypot(odo.state().x - rel.x(), odo.state().y - rel.y()));
    }
  }
  steps = odo.counters().steps;
  EXPECT_EQ(odo.counters().rejected(), 0);
  return worst;
}

}  // namespace

TEST(SimWheelSensors, ExactTicksIntegrateToTheTruth) {
  SimConfig cfg = exact(60.0);
  cfg.encoders.left_wheel_radius = 0.0762;  // unequal wheels: the kinematics must use both
  cfg.encoders.right_wheel_radius = 0.0779;
  cfg.encoders.track_width = 0.345;
  Result r;
  simulate(cfg, r);
  EXPECT_EQ(r.stats.tick_messages, 3001);
  EXPECT_EQ(r.stats.imu_messages, 6001);
  std::int64_t steps = 0;
  const double err = max_error(cfg, r.sink, steps);
  EXPECT_GE(steps, 2990);  // a held sample that the next one supersedes makes one step of two
  std::printf("60 s, %.1f m: ticks vs truth max %.4f m\n", r.stats.distance, err);
  // Quantisation only (1 count = 0.24 mm of wheel travel; heading error <= 2 counts / track).
  EXPECT_LT(err, 0.02);
  EXPECT_GT(r.stats.distance, 20.0);
  // The same run read with the wrong track width is off: the test can fail.
  SimConfig wrong = cfg;
  wrong.encoders.track_width = 0.33;
  EXPECT_GT(max_error(wrong, r.sink, steps), 10 * err);
}

TEST(SimWheelSensors, NarrowCountersWrapAndStillIntegrate) {
  SimConfig cfg = exact(40.0);
  cfg.encoders.counter_bits = 16;  // wraps every 15.8 m of wheel travel
  Result r;
  simulate(cfg, r);
  std::int64_t min_count = INT64_MAX, max_count = INT64_MIN;
  for (const auto& e : r.sink.events)
    if (e.channel == "WHEEL_TICKS") {
      wheel_ticks_t t;
      ASSERT_TRUE(sim_test::decode(e, t));
      min_count = std::min({min_count, t.left, t.right});
      max_count = std::max({max_count, t.left, t.right});
    }
  EXPECT_GE(min_count, 0);
  EXPECT_LE(max_count, 65535);
  EXPECT_GT(r.stats.distance, 16.0);  // at least one wrap
  std::int64_t steps = 0;
  EXPECT_LT(max_error(cfg, r.sink, steps), 0.02);
}

TEST(SimWheelSensors, GyroHasTheConfiguredBiasAndNoise) {
  SimConfig cfg = exact(60.0);
  cfg.gyro.bias = 0.02;
  cfg.gyro.noise_density = 2e-3;
  Result r;
  simulate(cfg, r);
  // Truth heading rate between consecutive truth samples (50 Hz) vs the gyro samples in between.
  std::vector<std::pair<std::int64_t, double>> heading;
  std::vector<std::pair<std::int64_t, double>> gyro;
  for (const auto& e : r.sink.events) {
    if (e.channel == "GROUND_TRUTH") {
      pose2d_t p;
      ASSERT_TRUE(sim_test::decode(e, p));
      heading.emplace_back(p.utime, p.theta);
    } else if (e.channel == "IMU") {
      imu_rates_t m;
      ASSERT_TRUE(sim_test::decode(e, m));
      EXPECT_EQ(m.gyro[0], 0.0);
      EXPECT_FALSE(m.has_accel);
      gyro.emplace_back(m.utime, m.gyro[2]);
    }
  }
  // Integrated gyro minus truth heading change over the run: bias * T + noise (sigma
  // density * sqrt(T) = 0.015 rad).
  double integral = 0.0;
  for (std::size_t k = 1; k < gyro.size(); ++k)
    integral += gyro[k].second * 1e-6 * static_cast<double>(gyro[k].first - gyro[k - 1].first);
  double turned = 0.0;
  for (std::size_t k = 1; k < heading.size(); ++k)
    turned += std::remainder(heading[k].second - heading[k - 1].second, 2 * M_PI);
  const double t = 1e-6 * static_cast<double>(gyro.back().first - gyro.front().first);
  EXPECT_NEAR((integral - turned) / t, cfg.gyro.bias, 4 * 0.015 / t + 2e-3);
  // Per-sample spread: successive differences while the true rate is constant cancel the rate;
  // their std is sqrt(2) sigma with sigma = density * sqrt(rate) = 0.02 rad/s.
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 1; k < gyro.size(); ++k) {
    const double d = gyro[k].second - gyro[k - 1].second;
    if (std::abs(d) < 0.2) {  // skip control changes
      sum += d * d;
      ++n;
    }
  }
  const double sigma = std::sqrt(sum / n / 2.0);
  EXPECT_NEAR(sigma / (cfg.gyro.noise_density * std::sqrt(cfg.gyro.rate)), 1.0, 0.15);
}

TEST(SimWheelSensors, OffByDefaultAndSeeded) {
  SimConfig plain;
  plain.duration = 2.0;
  plain.laps = 0;
  Result a;
  simulate(plain, a);
  for (const auto& e : a.sink.events) {
    EXPECT_NE(e.channel, "WHEEL_TICKS");
    EXPECT_NE(e.channel, "IMU");
  }
  SimConfig noisy = plain;
  noisy.encoders.enabled = noisy.gyro.enabled = true;
  Result b, c, d;
  simulate(noisy, b);
  simulate(noisy, c);
  noisy.seed = 2;
  simulate(noisy, d);
  ASSERT_EQ(b.sink.events.size(), c.sink.events.size());
  bool same_bc = true, same_bd = b.sink.events.size() == d.sink.events.size();
  for (std::size_t k = 0; k < b.sink.events.size(); ++k) {
    same_bc = same_bc && b.sink.events[k].payload == c.sink.events[k].payload;
    if (same_bd) same_bd = b.sink.events[k].payload == d.sink.events[k].payload;
  }
  EXPECT_TRUE(same_bc);
  EXPECT_FALSE(same_bd);
  // The truth is still written only at odometry and scan times.
  EXPECT_EQ(b.stats.truth_messages, a.stats.truth_messages);
}
