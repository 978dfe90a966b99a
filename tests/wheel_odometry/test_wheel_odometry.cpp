// WheelOdometry: exact arc integration against the analytic circle / line / spin and against
// an independent fine-step integrator; counter wrap; the per-wheel covariance against Monte
// Carlo; gyro fusion (inverse-variance weight, zero-velocity bias estimate); the plausibility
// gate (jumps, resets, time, gyro spikes and NaN never change later output); validate() names
// the field; zero allocations per step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/wheel_odometry/wheel_odometry.hpp"

namespace wo = sextant::wheel_odometry;
using std::numbers::pi;

namespace {

wo::WheelOdometryConfig base_config() {
  wo::WheelOdometryConfig c;
  c.ticks_per_revolution = 4096.0;
  c.left_wheel_radius = 0.1;
  c.right_wheel_radius = 0.1;
  c.track_width = 0.5;
  return c;
}

double metres_per_count(const wo::WheelOdometryConfig& c, bool left) {
  return 2.0 * pi * (left ? c.left_wheel_radius : c.right_wheel_radius) / c.ticks_per_revolution;
}

// Feeds `steps` samples, dt_us apart, with constant count increments per step.
struct TickFeed {
  std::int64_t t = 1'000'000, l = 0, r = 0;
  void start(wo::WheelOdometry& odo) {
    ASSERT_EQ(odo.step_ticks(t, l, r), wo::TickResult::kInitialized);
  }
  void drive(wo::WheelOdometry& odo, int steps, std::int64_t dl, std::int64_t dr,
             std::int64_t dt_us) {
    for (int k = 0; k < steps; ++k) {
      t += dt_us;
      l += dl;
      r += dr;
      ASSERT_EQ(odo.step_ticks(t, l, r), wo::TickResult::kIntegrated) << k;
    }
  }
};

double angle_diff(double a, double b) { return std::remainder(a - b, 2.0 * pi); }

}  // namespace

TEST(WheelOdometry, WrappedDeltaIsTheShortestSignedDifference) {
  EXPECT_EQ(wo::wrapped_delta(5, 65530, 16), 11);
  EXPECT_EQ(wo::wrapped_delta(65530, 5, 16), -11);
  EXPECT_EQ(wo::wrapped_delta(-32768, 32767, 16), 1);  // int16 overflow forward
  EXPECT_EQ(wo::wrapped_delta(3, 250, 8), 9);
  EXPECT_EQ(wo::wrapped_delta(INT64_MIN, INT64_MAX, 64), 1);
  EXPECT_EQ(wo::wrapped_delta(-2147483648LL, 2147483647LL, 32), 1);
  EXPECT_EQ(wo::wrapped_delta(100, 40, 32), 60);
  EXPECT_EQ(wo::wrapped_delta(40, 100, 64), -60);
  // 63 bits: the widest narrow counter, deltas at the edge of the signed range.
  EXPECT_EQ(wo::wrapped_delta(0, INT64_C(1) << 62, 63), -(INT64_C(1) << 62));
  EXPECT_EQ(wo::wrapped_delta((INT64_C(1) << 62) - 1, 0, 63), (INT64_C(1) << 62) - 1);
  EXPECT_EQ(wo::wrapped_delta(1, INT64_MAX, 63), 2);  // 2^63 - 1 wraps to 0 at 63 bits
}

// Constant wheel speeds trace a circle of radius R = (b/2)(d_r + d_l)/(d_r - d_l) through
// the heading change th = (d_r - d_l)/b: x = R sin th, y = R (1 - cos th). Exact arc steps
// compose exactly, so coarse steps (0.5 rad each) still land on it.
TEST(WheelOdometry, ArcsLinesAndSpinsMatchTheAnalyticPose) {
  const auto cfg = base_config();
  const double ml = metres_per_count(cfg, true), mr = metres_per_count(cfg, false);
  struct Case {
    std::int64_t dl, dr;
    int steps;
  };
  for (const Case cs :
       {Case{400, 400, 50}, Case{-300, -300, 20}, Case{200, 600, 30}, Case{700, 100, 25},
        Case{-500, 500, 40}, Case{900, -900, 7}, Case{1000, 1200, 3}, Case{-800, -200, 10}}) {
    wo::WheelOdometry odo(cfg);
    TickFeed run;
    run.start(odo);
    run.drive(odo, cs.steps, cs.dl, cs.dr, 100'000);
    const double d_l = ml * static_cast<double>(cs.dl * cs.steps);
    const double d_r = mr * static_cast<double>(cs.dr * cs.steps);
    const double th = (d_r - d_l) / cfg.track_width;
    const double s = 0.5 * (d_r + d_l);
    double x = s, y = 0.0;
    if (cs.dl != cs.dr) {
      const double radius = s / th;
      x = radius * std::sin(th);
      y = radius * (1.0 - std::cos(th));
    }
    const auto& st = odo.state();
    EXPECT_NEAR(st.x, x, 1e-9) << cs.dl << " " << cs.dr;
    EXPECT_NEAR(st.y, y, 1e-9) << cs.dl << " " << cs.dr;
    EXPECT_NEAR(angle_diff(st.theta, th), 0.0, 1e-12) << cs.dl << " " << cs.dr;
    EXPECT_GT(st.theta, -pi);
    EXPECT_LE(st.theta, pi);
    EXPECT_NEAR(st.v, s / (cs.steps * 0.1), 1e-9);
    EXPECT_NEAR(st.omega, th / (cs.steps * 0.1), 1e-9);
    EXPECT_EQ(st.utime, run.t);
  }
}

// Random wheel speeds, piecewise constant, unequal radii: against forward Euler with 2000
// substeps per step (an independent integrator, error O(1/substeps)).
TEST(WheelOdometry, RandomMotionMatchesAFineStepIntegrator) {
  auto cfg = base_config();
  cfg.left_wheel_radius = 0.098;
  cfg.right_wheel_radius = 0.1025;
  cfg.max_wheel_acceleration = 1e3;  // random speeds jump between steps
  const double ml = metres_per_count(cfg, true), mr = metres_per_count(cfg, false);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int64_t> counts(-200, 600);
  wo::WheelOdometry odo(cfg);
  TickFeed run;
  run.start(odo);
  double x = 0, y = 0, th = 0;
  for (int k = 0; k < 300; ++k) {
    const std::int64_t dl = counts(rng), dr = counts(rng);
    run.drive(odo, 1, dl, dr, 50'000);
    const double d_l = ml * static_cast<double>(dl), d_r = mr * static_cast<double>(dr);
    constexpr int kSub = 2000;
    for (int i = 0; i < kSub; ++i) {
      const double ds = 0.5 * (d_l + d_r) / kSub, dth = (d_r - d_l) / cfg.track_width / kSub;
      x += ds * std::cos(th + 0.5 * dth);
      y += ds * std::sin(th + 0.5 * dth);
      th += dth;
    }
  }
  EXPECT_NEAR(odo.state().x, x, 1e-6);
  EXPECT_NEAR(odo.state().y, y, 1e-6);
  EXPECT_NEAR(angle_diff(odo.state().theta, th), 0.0, 1e-9);
  EXPECT_GT(std::hypot(x, y), 1.0);  // the path went somewhere
}

// A 16-bit counter that wraps many times gives exactly the 64-bit result.
TEST(WheelOdometry, WrappingCountersGiveTheSameResult) {
  auto cfg = base_config();
  cfg.max_wheel_speed = 20.0;
  cfg.max_wheel_acceleration = 1e4;
  wo::WheelOdometry wide(cfg), narrow(cfg);
  std::int64_t t = 0, l = 0, r = 0;
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::int64_t> counts(-900, 1500);
  for (int k = 0; k < 2000; ++k) {
    t += 20'000;
    l += counts(rng);
    r += counts(rng);
    (void)wide.step_ticks(t, l, r, 64);
    // The sensor reports an unsigned 16-bit register.
    (void)narrow.step_ticks(t, l & 0xffff, r & 0xffff, 16);
  }
  EXPECT_GT(std::abs(l), 200000);  // wrapped several times
  EXPECT_EQ(narrow.counters().steps, 1999);
  EXPECT_EQ(wide.state().x, narrow.state().x);
  EXPECT_EQ(wide.state().y, narrow.state().y);
  EXPECT_EQ(wide.state().theta, narrow.state().theta);
}

// The propagated covariance against the sample covariance of 3000 noisy rollouts with wheel
// travel errors ~ N(0, k |d|) per step (fine counts so quantisation is negligible).
TEST(WheelOdometry, CovarianceMatchesMonteCarlo) {
  auto cfg = base_config();
  cfg.ticks_per_revolution = 1e7;
  cfg.left_wheel_variance_per_metre = 4e-4;
  cfg.right_wheel_variance_per_metre = 1e-4;
  cfg.max_wheel_acceleration = 1e3;
  const double ml = metres_per_count(cfg, true), mr = metres_per_count(cfg, false);
  constexpr int kSteps = 40;
  const double step_l = 0.05, step_r = 0.07;  // [m] an arc to the left
  wo::WheelOdometry nominal(cfg);
  {
    std::int64_t t = 0;
    double l = 0, r = 0;
    (void)nominal.step_ticks(t, 0, 0);
    for (int k = 0; k < kSteps; ++k) {
      t += 100'000;
      l += step_l;
      r += step_r;
      (void)nominal.step_ticks(t, std::llround(l / ml), std::llround(r / mr));
    }
  }
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01;
  constexpr int kRuns = 3000;
  std::vector<Eigen::Vector3d> ends;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int run = 0; run < kRuns; ++run) {
    wo::WheelOdometry odo(cfg);
    std::int64_t t = 0;
    double l = 0, r = 0;
    (void)odo.step_ticks(t, 0, 0);
    for (int k = 0; k < kSteps; ++k) {
      t += 100'000;
      l += step_l + std::sqrt(cfg.left_wheel_variance_per_metre * step_l) * n01(rng);
      r += step_r + std::sqrt(cfg.right_wheel_variance_per_metre * step_r) * n01(rng);
      ASSERT_EQ(odo.step_ticks(t, std::llround(l / ml), std::llround(r / mr)),
                wo::TickResult::kIntegrated);
    }
    ends.emplace_back(odo.state().x, odo.state().y, odo.state().theta);
    mean += ends.back();
  }
  mean /= kRuns;
  Eigen::Matrix3d sample = Eigen::Matrix3d::Zero();
  for (const auto& e : ends) sample += (e - mean) * (e - mean).transpose();
  sample /= kRuns - 1;
  const Eigen::Matrix3d& p = nominal.state().cov;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(sample(i, i) / p(i, i), 1.0, 0.1) << i;  // 3000 samples: ~2.6 % std
    for (int j = 0; j < i; ++j) {
      const double rho_p = p(i, j) / std::sqrt(p(i, i) * p(j, j));
      const double rho_s = sample(i, j) / std::sqrt(sample(i, i) * sample(j, j));
      EXPECT_NEAR(rho_s, rho_p, 0.05) << i << j;
    }
  }
  EXPECT_GT(p(0, 0), 0.0);
}

// One step with wheels and gyro: the fused heading change is the inverse-variance combination.
TEST(WheelOdometry, GyroFusionIsInverseVarianceWeighted) {
  auto cfg = base_config();
  cfg.gyro_bias_random_walk = 0.0;
  cfg.gyro_initial_bias_sigma = 0.0;  // bias known (0): var_gyro = sigma_g^2 dt
  cfg.gyro_noise_density = 0.01;
  const double ml = metres_per_count(cfg, true), mr = metres_per_count(cfg, false);
  wo::WheelOdometry odo(cfg);
  const double gyro_rate = 0.3;  // [rad/s], the wheels say otherwise
  ASSERT_EQ(odo.add_gyro(0, gyro_rate), wo::GyroResult::kAccepted);
  ASSERT_EQ(odo.step_ticks(0, 0, 0), wo::TickResult::kInitialized);
  ASSERT_EQ(odo.add_gyro(100'000, gyro_rate), wo::GyroResult::kAccepted);
  ASSERT_EQ(odo.step_ticks(100'000, 100, 300), wo::TickResult::kIntegrated);
  const double d_l = 100 * ml, d_r = 300 * mr, b = cfg.track_width, dt = 0.1;
  const double var_w =
      (cfg.left_wheel_variance_per_metre * d_l + cfg.right_wheel_variance_per_metre * d_r) /
      (b * b);
  const double var_g = cfg.gyro_noise_density * cfg.gyro_noise_density * dt;
  const double w = var_w / (var_w + var_g);
  const double dth = (1 - w) * (d_r - d_l) / b + w * gyro_rate * dt;
  EXPECT_GT(w, 0.2);
  EXPECT_LT(w, 0.999);
  EXPECT_NEAR(odo.state().theta, dth, 1e-12);
  EXPECT_NEAR(odo.state().cov(2, 2), var_w * var_g / (var_w + var_g), 1e-15);
  EXPECT_EQ(odo.counters().steps_with_gyro, 1);
}

// A gyro with a 0.05 rad/s bias: 5 s standing still estimate it (zero-velocity updates), then
// a spin whose wheel heading is 10 % off (slip, wrong track width) follows the gyro.
TEST(WheelOdometry, StandstillEstimatesTheGyroBiasAndTheGyroCorrectsWheelHeading) {
  auto cfg = base_config();
  cfg.gyro_noise_density = 1e-3;
  const double bias = 0.05, true_rate = 0.8;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  const double noise = cfg.gyro_noise_density / std::sqrt(0.01);  // per 100 Hz sample
  wo::WheelOdometry odo(cfg), wheels_only(cfg);
  std::int64_t t = 0, l = 0, r = 0;
  double truth = 0.0;
  // Spin in place: d_r = -d_l, wheel heading change per 20 ms = 1.1 * true (10 % too large).
  const double ml = metres_per_count(cfg, true);
  const double per_step = 1.1 * true_rate * 0.02 * cfg.track_width / 2.0;  // [m] per wheel
  const auto counts = static_cast<std::int64_t>(std::llround(per_step / ml));
  const double wheel_rate = 2.0 * counts * ml / cfg.track_width / 0.02;
  for (int k = 0; k <= 1000; ++k) {  // 10 s of gyro at 100 Hz, ticks at 50 Hz
    const bool moving = k > 500;
    const double rate = moving ? wheel_rate / 1.1 : 0.0;
    ASSERT_EQ(odo.add_gyro(t, rate + bias + noise * n01(rng)), wo::GyroResult::kAccepted) << k;
    if (k % 2 == 0) {
      if (moving) {
        l -= counts;
        r += counts;
      }
      (void)odo.step_ticks(t, l, r);
      (void)wheels_only.step_ticks(t, l, r);
    }
    if (moving) truth += rate * 0.01;
    t += 10'000;
  }
  EXPECT_NEAR(odo.gyro_bias(), bias, 3e-3);
  EXPECT_GT(odo.counters().bias_updates, 200);
  const double err_fused = std::abs(angle_diff(odo.state().theta, truth));
  const double err_wheels = std::abs(angle_diff(wheels_only.state().theta, truth));
  EXPECT_GT(err_wheels, 0.3);  // 10 % of ~4 rad
  EXPECT_LT(err_fused, 0.1 * err_wheels);
  EXPECT_LT(odo.state().cov(2, 2), wheels_only.state().cov(2, 2));
}

// A counter glitch in one sample is rejected; the next sample is measured from the last good
// one, and the result equals the clean run (constant speeds: one long arc = two short ones).
TEST(WheelOdometry, OneJumpIsRejectedAndChangesNothing) {
  const auto cfg = base_config();
  wo::WheelOdometry clean(cfg), dirty(cfg);
  TickFeed a, b;
  a.start(clean);
  b.start(dirty);
  a.drive(clean, 40, 300, 350, 100'000);
  b.drive(dirty, 20, 300, 350, 100'000);
  EXPECT_EQ(dirty.step_ticks(b.t + 100'000, b.l + 300 + 1'000'000, b.r + 350),
            wo::TickResult::kRejectedJump);
  EXPECT_EQ(dirty.step_ticks(b.t, b.l, b.r), wo::TickResult::kRejectedTime);
  b.t += 100'000;
  b.l += 300;
  b.r += 350;
  b.drive(dirty, 19, 300, 350, 100'000);
  EXPECT_NEAR(dirty.state().x, clean.state().x, 1e-12);
  EXPECT_NEAR(dirty.state().y, clean.state().y, 1e-12);
  EXPECT_NEAR(dirty.state().theta, clean.state().theta, 1e-12);
  EXPECT_EQ(dirty.counters().rejected_jump, 1);
  EXPECT_EQ(dirty.counters().rejected_time, 1);
  EXPECT_EQ(dirty.counters().reanchors, 0);
  // A speed change beyond the acceleration limit (2 m/s^2; 1 m/s within 20 ms) is held; the
  // next sample (2 counts from the last good sample) supersedes it: the glitch went away.
  auto slow = cfg;
  slow.max_wheel_acceleration = 2.0;
  wo::WheelOdometry gated(slow);
  TickFeed c;
  c.start(gated);
  c.drive(gated, 1, 0, 0, 20'000);
  EXPECT_EQ(gated.step_ticks(c.t + 20'000, 130, 130), wo::TickResult::kHeld);  // 1 m/s
  EXPECT_EQ(gated.step_ticks(c.t + 40'000, 2, 2), wo::TickResult::kIntegrated);
  EXPECT_EQ(gated.counters().held, 1);
  EXPECT_EQ(gated.counters().rejected_jump, 0);
  EXPECT_EQ(gated.counters().confirmed_accelerations, 0);
  // Held, then a sample too fast from both the last good and the held one: a jump.
  EXPECT_EQ(gated.step_ticks(c.t + 60'000, 132, 132), wo::TickResult::kHeld);
  EXPECT_EQ(gated.step_ticks(c.t + 80'000, 100'000, 2), wo::TickResult::kRejectedJump);
  EXPECT_EQ(gated.counters().rejected_jump, 2);
  EXPECT_EQ(gated.step_ticks(c.t + 100'000, 3, 3), wo::TickResult::kIntegrated);
  EXPECT_NEAR(gated.state().x, 3 * metres_per_count(cfg, true), 1e-12);
}

// A real hard start (a velocity-commanded base, the simulator's unicycle): the first fast
// sample is held, the next confirms it, and no motion is lost.
TEST(WheelOdometry, AConfirmedHardStartIsIntegratedWhole) {
  auto cfg = base_config();
  cfg.max_wheel_acceleration = 2.0;
  const double ml = metres_per_count(cfg, true);
  wo::WheelOdometry odo(cfg);
  TickFeed f;
  f.start(odo);
  f.drive(odo, 5, 0, 0, 20'000);
  f.t += 20'000;
  f.l += 130;
  f.r += 130;
  EXPECT_EQ(odo.step_ticks(f.t, f.l, f.r), wo::TickResult::kHeld);
  f.drive(odo, 10, 130, 130, 20'000);
  EXPECT_NEAR(odo.state().x, 11 * 130 * ml, 1e-12);
  EXPECT_EQ(odo.counters().confirmed_accelerations, 1);
  EXPECT_EQ(odo.counters().rejected_jump, 0);
  // A hard stop, likewise.
  f.t += 20'000;
  EXPECT_EQ(odo.step_ticks(f.t, f.l, f.r), wo::TickResult::kHeld);
  f.drive(odo, 3, 0, 0, 20'000);
  EXPECT_NEAR(odo.state().x, 11 * 130 * ml, 1e-12);
  EXPECT_EQ(odo.counters().confirmed_accelerations, 2);
}

// A counter reset (the encoder re-plugged): the first sample after it is rejected, the second
// confirms it and becomes the new reference; only the step across the reset is lost.
TEST(WheelOdometry, ACounterResetReanchorsAfterOneSample) {
  const auto cfg = base_config();
  const double ml = metres_per_count(cfg, true);
  wo::WheelOdometry odo(cfg);
  TickFeed run;
  run.start(odo);
  run.drive(odo, 10, 200, 200, 20'000);
  run.l = run.r = 5'000'000;  // counters jump
  run.t += 20'000;
  EXPECT_EQ(odo.step_ticks(run.t, run.l, run.r), wo::TickResult::kRejectedJump);
  run.t += 20'000;
  run.l += 200;
  run.r += 200;
  EXPECT_EQ(odo.step_ticks(run.t, run.l, run.r), wo::TickResult::kReanchored);
  run.drive(odo, 10, 200, 200, 20'000);
  EXPECT_NEAR(odo.state().x, 21 * 200 * ml, 1e-9);  // 10 + 1 + 10 steps, the reset one lost
  EXPECT_NEAR(odo.state().y, 0.0, 1e-12);
  EXPECT_EQ(odo.counters().reanchors, 1);
}

// A clock step back: without restart_time every later sample is rejected as going back in time;
// after it (the daemon calls it on a confirmed time jump) the odometry goes on from its pose.
TEST(WheelOdometry, RestartTimeContinuesAfterAClockStepBack) {
  const auto cfg = base_config();
  const double ml = metres_per_count(cfg, true);
  wo::WheelOdometry odo(cfg);
  TickFeed run;
  run.start(odo);
  run.drive(odo, 10, 200, 200, 20'000);
  run.t -= 3LL * 3600 * 1'000'000;
  run.l += 200;
  run.r += 200;
  EXPECT_EQ(odo.step_ticks(run.t, run.l, run.r), wo::TickResult::kRejectedTime);
  odo.restart_time();
  EXPECT_EQ(odo.step_ticks(run.t, run.l, run.r), wo::TickResult::kInitialized);
  run.drive(odo, 10, 200, 200, 20'000);
  EXPECT_NEAR(odo.state().x, 20 * 200 * ml, 1e-9);  // 10 + 10 steps, the one over the step lost
  EXPECT_NEAR(odo.state().y, 0.0, 1e-12);
}

// Gyro NaN, +-inf, a 1e6 rad/s spike, a step beyond the acceleration limit and a time going
// backwards are rejected; with a constant true rate the result equals the clean run exactly.
TEST(WheelOdometry, GyroSpikesAndNonFiniteSamplesNeverPoisonTheHeading) {
  const auto cfg = base_config();
  wo::WheelOdometry clean(cfg), dirty(cfg);
  std::int64_t t = 0, l = 0, r = 0;
  const double rate = 0.4;
  for (int k = 0; k < 200; ++k) {
    (void)clean.add_gyro(t, rate);
    (void)dirty.add_gyro(t, rate);
    if (k % 37 == 5) {
      EXPECT_EQ(dirty.add_gyro(t + 1, std::nan("")), wo::GyroResult::kRejectedNonFinite);
      EXPECT_EQ(dirty.add_gyro(t + 2, INFINITY), wo::GyroResult::kRejectedNonFinite);
      EXPECT_EQ(dirty.add_gyro(t + 3, 1e6), wo::GyroResult::kRejectedSpike);
      EXPECT_EQ(dirty.add_gyro(t + 4, rate + 5.0), wo::GyroResult::kRejectedSpike);
      EXPECT_EQ(dirty.add_gyro(t - 5, rate), wo::GyroResult::kRejectedTime);
    }
    if (k % 2 == 0) {
      l += 40;
      r += 80;
      (void)clean.step_ticks(t, l, r);
      (void)dirty.step_ticks(t, l, r);
    }
    t += 10'000;
  }
  EXPECT_EQ(dirty.counters().gyro_rejected_nonfinite, 12);
  EXPECT_EQ(dirty.counters().gyro_rejected_spike, 12);
  EXPECT_EQ(dirty.counters().gyro_rejected_time, 6);
  EXPECT_GT(clean.counters().steps_with_gyro, 90);
  EXPECT_EQ(dirty.state().theta, clean.state().theta);
  EXPECT_EQ(dirty.state().x, clean.state().x);
  EXPECT_EQ(dirty.state().cov, clean.state().cov);
}

TEST(WheelOdometry, BadCounterWidthAndBadConfigAreNamed) {
  wo::WheelOdometry odo(base_config());
  EXPECT_EQ(odo.step_ticks(0, 0, 0, 7), wo::TickResult::kRejectedCounter);
  EXPECT_EQ(odo.step_ticks(0, 0, 0, 65), wo::TickResult::kRejectedCounter);
  EXPECT_EQ(odo.counters().rejected_counter, 2);

  struct Field {
    const char* name;
    double wo::WheelOdometryConfig::*member;
    double bad;
  };
  using C = wo::WheelOdometryConfig;
  for (const Field f :
       {Field{"ticks_per_revolution", &C::ticks_per_revolution, 0.0},
        Field{"left_wheel_radius", &C::left_wheel_radius, -0.1},
        Field{"right_wheel_radius", &C::right_wheel_radius, NAN},
        Field{"track_width", &C::track_width, INFINITY},
        Field{"left_wheel_variance_per_metre", &C::left_wheel_variance_per_metre, -1.0},
        Field{"right_wheel_variance_per_metre", &C::right_wheel_variance_per_metre, NAN},
        Field{"gyro_noise_density", &C::gyro_noise_density, 0.0},
        Field{"gyro_bias_random_walk", &C::gyro_bias_random_walk, -1.0},
        Field{"gyro_initial_bias_sigma", &C::gyro_initial_bias_sigma, NAN},
        Field{"gyro_timeout", &C::gyro_timeout, 0.0},
        Field{"max_wheel_speed", &C::max_wheel_speed, 0.0},
        Field{"max_wheel_acceleration", &C::max_wheel_acceleration, -2.0},
        Field{"max_yaw_rate", &C::max_yaw_rate, NAN},
        Field{"max_yaw_acceleration", &C::max_yaw_acceleration, 0.0},
        Field{"yaw_rate_noise_step", &C::yaw_rate_noise_step, -0.5}}) {
    C c;
    EXPECT_EQ(c.validate(), "");
    c.*f.member = f.bad;
    EXPECT_EQ(c.validate().rfind(f.name, 0), 0u) << f.name << ": " << c.validate();
    EXPECT_THROW(wo::WheelOdometry{c}, std::invalid_argument) << f.name;
  }
}

TEST(WheelOdometry, StepsAllocateNothing) {
  wo::WheelOdometry odo(base_config());
  std::int64_t t = 0;
  sextant::AllocationScope scope;
  for (int k = 0; k < 10000; ++k) {
    (void)odo.add_gyro(t, 0.1);
    (void)odo.step_ticks(t, 7 * k, 9 * k, 32);
    if (k % 100 == 0) (void)odo.step_ticks(t + 1, 1'000'000'000, 0);  // rejected
    t += 10'000;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GT(odo.counters().steps_with_gyro, 9000);
}
