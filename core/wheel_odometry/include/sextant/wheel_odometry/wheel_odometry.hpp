#pragma once
// Differential-drive wheel odometry from cumulative encoder counts, with optional gyro yaw-rate
// fusion for the heading. Frames: the pose is of the base frame (x forward, y left) in the
// odometry frame `odom`, which is the base pose at the first tick sample (0, 0, 0).
//
// Kinematics of one step (between two accepted tick samples, dt apart):
//   d_l = 2 pi r_l n_l / N,  d_r = 2 pi r_r n_r / N    wheel travel [m] from count deltas n
//   ds = (d_r + d_l) / 2,    dth = (d_r - d_l) / b     arc length, heading change (b = track)
// integrated exactly on the circular arc that constant wheel speeds trace:
//   x += c cos(th + dth/2),  y += c sin(th + dth/2),  th += dth,
//   c = ds sin(dth/2) / (dth/2)                        (the chord; c = ds when dth = 0).
// Count deltas are taken modulo 2^counter_bits into [-2^(bits-1), 2^(bits-1)), so counters
// that wrap between samples are handled (wheel_ticks_t).
//
// Gyro fusion: the gyro's integrated angle over the step (trapezoid over its samples, minus the
// estimated bias * dt) and the wheels' dth are combined with inverse-variance weights
//   dth_f = (1 - w) dth_wheels + w dth_gyro,  w = var_wheels / (var_wheels + var_gyro),
//   var_wheels = (k_r |d_r| + k_l |d_l|) / b^2,  var_gyro = sigma_g^2 dt + P_bias H dt,
// the minimum-variance combination of two independent estimates. The bias error is the same in
// every step, so it is weighted as if correlated over the horizon H (gyro_bias_horizon): over
// H its heading error P_bias H^2 is what the per-step terms add up to. The bias is estimated
// only while both wheels stand still (zero-velocity update: scalar Kalman filter, measurement
// = mean raw gyro rate, noise sigma_g^2 / dt, random-walk process noise q^2 dt); with the
// wheels still, var_wheels = 0 and the heading follows them (no gyro drift at rest). Learning
// the bias against the wheels while driving cannot beat the wheels' own heading in the long
// run (the same wheel data would both calibrate and be corrected), so it is not done: a robot
// that never stops keeps the initial bias uncertainty, and its heading leans on the wheels.
//
// Covariance (first-order propagation, Siegwart et al. eq. 5.6-5.13 with the exact arc):
//   P' = F_p P F_p^T + F_u Q F_u^T,  u = (ds, dth_f),  noise (e_r, e_l, e_g) with
//   Q = diag(k_r |d_r|, k_l |d_l|, var_gyro),  du/de = [[1/2, 1/2, 0], [(1-w)/b, -(1-w)/b, w]]
// (without a gyro w = 0). P starts at zero: the odom frame is the first pose.
//
// Plausibility gate (WheelOdometryConfig): tick samples with a time not after the previous
// one, an invalid counter width or a wheel speed beyond max_wheel_speed are rejected and
// counted. A sample whose wheel speeds change by more than max_wheel_acceleration * dt is
// held (not integrated, not published) and decided by the next sample: if that one is
// plausible from the last accepted sample, the held one is superseded (a glitch that went
// away: the counts are cumulative, so no motion is lost); else, if its speed is plausible from
// the held one, both steps are integrated (a real hard start or stop, e.g. a
// velocity-commanded base); else the held sample counts as rejected_jump. A count jump below
// the speed limit that persists is indistinguishable from motion and is integrated.
// Gyro samples that are non-finite, beyond max_yaw_rate or a step beyond max_yaw_acceleration
// are rejected and counted. A rejected sample changes nothing.
//
// Allocation: none (fixed-size state). step_ticks() costs well under 1 us
// (tests/bench/wheel_odometry).
#include <Eigen/Core>
#include <cstdint>

#include "sextant/wheel_odometry/wheel_odometry_config.hpp"

namespace sextant::wheel_odometry {

// The integrated state after the last accepted tick sample.
struct OdometryState {
  std::int64_t utime = 0;  // [us] of the last accepted tick sample
  double x = 0.0;          // [m] in odom
  double y = 0.0;          // [m] in odom
  double theta = 0.0;      // [rad] in (-pi, pi]
  double v = 0.0;          // [m/s] forward speed over the last step (ds / dt)
  double omega = 0.0;      // [rad/s] yaw rate over the last step (dth_f / dt)
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();  // of (x, y, theta) in odom
};

enum class TickResult {
  kInitialized,      // first sample (or first after reset()): the reference, no motion
  kIntegrated,       // a step was integrated
  kReanchored,       // the previous rejected sample was confirmed as the new reference
  kRejectedTime,     // utime not after the last accepted sample
  kRejectedCounter,  // counter_bits outside [8, 64]
  kHeld,             // speed change beyond max_wheel_acceleration: the next sample decides
  kRejectedJump,     // wheel speed implausible (or a held sample refuted, counted then)
};

enum class GyroResult { kAccepted, kRejectedNonFinite, kRejectedSpike, kRejectedTime };

struct WheelOdometryCounters {
  std::int64_t ticks = 0;            // tick samples given
  std::int64_t steps = 0;            // steps integrated
  std::int64_t steps_with_gyro = 0;  // of those, fused with the gyro
  std::int64_t rejected_time = 0;
  std::int64_t rejected_counter = 0;
  std::int64_t rejected_jump = 0;
  std::int64_t reanchors = 0;
  std::int64_t held = 0;                     // samples held for an implausible speed change
  std::int64_t confirmed_accelerations = 0;  // of those, confirmed by the next sample
  std::int64_t gyro = 0;                     // gyro samples given
  std::int64_t gyro_rejected_nonfinite = 0;
  std::int64_t gyro_rejected_spike = 0;
  std::int64_t gyro_rejected_time = 0;
  std::int64_t bias_updates = 0;  // zero-velocity bias updates
  [[nodiscard]] std::int64_t rejected() const noexcept {
    return rejected_time + rejected_counter + rejected_jump + gyro_rejected_nonfinite +
           gyro_rejected_spike + gyro_rejected_time;
  }
};

// Signed difference cur - prev of two readings of a `bits`-bit counter, modulo 2^bits, in
// [-2^(bits-1), 2^(bits-1)). bits in [8, 64].
[[nodiscard]] std::int64_t wrapped_delta(std::int64_t cur, std::int64_t prev, int bits) noexcept;

class WheelOdometry {
 public:
  // `config` must be valid (config.validate() == ""), else std::invalid_argument.
  explicit WheelOdometry(const WheelOdometryConfig& config);

  // One sample of the two cumulative counters at `utime` [us].
  [[nodiscard]] TickResult step_ticks(std::int64_t utime, std::int64_t left, std::int64_t right,
                                      int counter_bits = 64) noexcept;
  // One gyro sample: yaw rate [rad/s] about the base's z axis (counter-clockwise positive).
  [[nodiscard]] GyroResult add_gyro(std::int64_t utime, double yaw_rate) noexcept;

  // Forgets everything (pose, covariance, references, bias estimate); counters are kept.
  void reset() noexcept;
  // After a clock step (the daemon runtime confirmed a time jump): forgets the tick and gyro
  // references, so the next samples start a new time base; the pose, its covariance and the
  // bias estimate are kept (the motion over the step itself is lost).
  void restart_time() noexcept;

  [[nodiscard]] const OdometryState& state() const noexcept { return state_; }
  [[nodiscard]] const WheelOdometryCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const WheelOdometryConfig& config() const noexcept { return config_; }
  // Current gyro bias estimate [rad/s] and its variance [rad^2/s^2].
  [[nodiscard]] double gyro_bias() const noexcept { return bias_; }
  [[nodiscard]] double gyro_bias_variance() const noexcept { return bias_var_; }

 private:
  struct TickRef {
    bool valid = false;
    std::int64_t utime = 0, left = 0, right = 0;
  };
  enum class Check { kOk, kTooFast, kAcceleration };
  // Wheel travel d_l, d_r [m] of the step from `from` to (utime, left, right), and whether its
  // wheel speeds are plausible; the speed change against prev_speed (left, right [m/s]) is
  // checked unless it is nullptr.
  [[nodiscard]] Check check_step(const TickRef& from, std::int64_t utime, std::int64_t left,
                                 std::int64_t right, int bits, const double* prev_speed,
                                 double& d_l, double& d_r) const noexcept;
  void integrate(std::int64_t utime, double dt, double d_l, double d_r) noexcept;
  // The gyro's raw integrated angle at `utime`, extrapolated from the last accepted sample.
  [[nodiscard]] double gyro_angle_at(std::int64_t utime) const noexcept;
  [[nodiscard]] bool gyro_fresh(std::int64_t utime) const noexcept;

  WheelOdometryConfig config_;
  double metres_per_count_l_ = 0.0, metres_per_count_r_ = 0.0;
  OdometryState state_;
  WheelOdometryCounters counters_;
  TickRef ref_;      // last accepted tick sample
  TickRef pending_;  // last sample rejected as too fast, a candidate reference
  TickRef held_;     // a sample with an implausible speed change, decided by the next one
  double v_l_ = 0.0, v_r_ = 0.0;  // [m/s] wheel speeds of the last step
  bool have_speed_ = false;

  // Gyro: raw angle integral (trapezoid) at the last accepted sample.
  bool gyro_valid_ = false;
  std::int64_t gyro_utime_ = 0;
  double gyro_rate_ = 0.0;   // [rad/s] last accepted raw rate
  double gyro_angle_ = 0.0;  // [rad] integral of the raw rate up to gyro_utime_
  bool gyro_at_ref_valid_ = false;
  double gyro_angle_at_ref_ = 0.0;  // gyro_angle_at(ref_.utime)
  double bias_ = 0.0, bias_var_ = 0.0;
};

}  // namespace sextant::wheel_odometry
