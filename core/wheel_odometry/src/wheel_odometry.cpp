// Differential-drive odometry: equations in wheel_odometry.hpp.
#include "sextant/wheel_odometry/wheel_odometry.hpp"

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace sextant::wheel_odometry {
namespace {

constexpr double kUsToS = 1e-6;

// sin(h) / h and its derivative, with series near 0 (relative error < 1e-16 for |h| < 1e-4).
void sinc_and_derivative(double h, double& s, double& ds) noexcept {
  if (std::abs(h) < 1e-4) {
    s = 1.0 - h * h / 6.0;
    ds = -h / 3.0;
  } else {
    s = std::sin(h) / h;
    ds = (h * std::cos(h) - std::sin(h)) / (h * h);
  }
}

double wrap_angle(double a) noexcept {
  a = std::remainder(a, 2.0 * std::numbers::pi);  // [-pi, pi]
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

}  // namespace

std::int64_t wrapped_delta(std::int64_t cur, std::int64_t prev, int bits) noexcept {
  const std::uint64_t diff = static_cast<std::uint64_t>(cur) - static_cast<std::uint64_t>(prev);
  if (bits >= 64) return static_cast<std::int64_t>(diff);
  const std::uint64_t modulus = std::uint64_t{1} << bits;
  const std::uint64_t d = diff & (modulus - 1);
  const std::uint64_t half = modulus >> 1;
  // d - modulus in unsigned arithmetic: the two's-complement value of a negative delta (no
  // signed overflow for any width, C++20 conversion rules).
  return d >= half ? static_cast<std::int64_t>(d - modulus) : static_cast<std::int64_t>(d);
}

WheelOdometry::WheelOdometry(const WheelOdometryConfig& config) : config_(config) {
  if (const std::string err = config_.validate(); !err.empty())
    throw std::invalid_argument("WheelOdometryConfig: " + err);
  metres_per_count_l_ =
      2.0 * std::numbers::pi * config_.left_wheel_radius / config_.ticks_per_revolution;
  metres_per_count_r_ =
      2.0 * std::numbers::pi * config_.right_wheel_radius / config_.ticks_per_revolution;
  reset();
}

void WheelOdometry::reset() noexcept {
  restart_time();
  state_ = OdometryState{};
  bias_ = 0.0;
  bias_var_ = config_.gyro_initial_bias_sigma * config_.gyro_initial_bias_sigma;
}

void WheelOdometry::restart_time() noexcept {
  ref_ = TickRef{};
  pending_ = TickRef{};
  held_ = TickRef{};
  v_l_ = v_r_ = 0.0;
  have_speed_ = false;
  gyro_valid_ = false;
  gyro_utime_ = 0;
  gyro_rate_ = gyro_angle_ = 0.0;
  gyro_at_ref_valid_ = false;
  gyro_angle_at_ref_ = 0.0;
}

double WheelOdometry::gyro_angle_at(std::int64_t utime) const noexcept {
  return gyro_angle_ + gyro_rate_ * static_cast<double>(utime - gyro_utime_) * kUsToS;
}

bool WheelOdometry::gyro_fresh(std::int64_t utime) const noexcept {
  if (!gyro_valid_) return false;
  const double age = std::abs(static_cast<double>(utime - gyro_utime_)) * kUsToS;
  return age <= config_.gyro_timeout;
}

WheelOdometry::Check WheelOdometry::check_step(const TickRef& from, std::int64_t utime,
                                               std::int64_t left, std::int64_t right, int bits,
                                               const double* prev_speed, double& d_l,
                                               double& d_r) const noexcept {
  const double dt = static_cast<double>(utime - from.utime) * kUsToS;
  d_l = static_cast<double>(wrapped_delta(left, from.left, bits)) * metres_per_count_l_;
  d_r = static_cast<double>(wrapped_delta(right, from.right, bits)) * metres_per_count_r_;
  const double v_l = d_l / dt, v_r = d_r / dt;
  const double vmax = config_.max_wheel_speed;
  if (!(std::abs(v_l) <= vmax && std::abs(v_r) <= vmax)) return Check::kTooFast;
  if (prev_speed != nullptr) {
    // Speed change within a * dt, plus two counts' worth of speed (quantisation).
    const double a = config_.max_wheel_acceleration * dt;
    if (!(std::abs(v_l - prev_speed[0]) <= a + 2.0 * metres_per_count_l_ / dt) ||
        !(std::abs(v_r - prev_speed[1]) <= a + 2.0 * metres_per_count_r_ / dt))
      return Check::kAcceleration;
  }
  return Check::kOk;
}

TickResult WheelOdometry::step_ticks(std::int64_t utime, std::int64_t left, std::int64_t right,
                                     int counter_bits) noexcept {
  ++counters_.ticks;
  if (counter_bits < 8 || counter_bits > 64) {
    ++counters_.rejected_counter;
    return TickResult::kRejectedCounter;
  }
  if (!ref_.valid) {
    ref_ = TickRef{true, utime, left, right};
    state_.utime = utime;
    gyro_at_ref_valid_ = gyro_fresh(utime);
    gyro_angle_at_ref_ = gyro_angle_at(utime);
    return TickResult::kInitialized;
  }
  const TickRef& last = held_.valid ? held_ : ref_;
  if (utime <= last.utime) {
    ++counters_.rejected_time;
    return TickResult::kRejectedTime;
  }
  const auto seconds = [](std::int64_t a, std::int64_t b) {
    return static_cast<double>(b - a) * kUsToS;
  };
  double d_l = 0.0, d_r = 0.0;
  // 1. A held sample (plausible speed, implausible speed change) is decided by this one.
  //    If this sample is plausible from ref_ over the longer interval, the held one is
  //    superseded (a glitch that went away; the cumulative counts lose no motion). Else, if
  //    this sample's speed is plausible from the held one, both steps are integrated (a real
  //    hard start or stop). Else the held sample was a jump and this one is judged from ref_.
  if (held_.valid) {
    const TickRef held = held_;
    held_.valid = false;
    const double prev_speed[2] = {v_l_, v_r_};
    if (check_step(ref_, utime, left, right, counter_bits, have_speed_ ? prev_speed : nullptr, d_l,
                   d_r) == Check::kOk) {
      integrate(utime, seconds(ref_.utime, utime), d_l, d_r);
      ref_ = TickRef{true, utime, left, right};
      pending_.valid = false;
      return TickResult::kIntegrated;
    }
    if (check_step(held, utime, left, right, counter_bits, nullptr, d_l, d_r) == Check::kOk) {
      double h_l = 0.0, h_r = 0.0;
      (void)check_step(ref_, held.utime, held.left, held.right, counter_bits, nullptr, h_l, h_r);
      ++counters_.confirmed_accelerations;
      integrate(held.utime, seconds(ref_.utime, held.utime), h_l, h_r);
      integrate(utime, seconds(held.utime, utime), d_l, d_r);
      ref_ = TickRef{true, utime, left, right};
      pending_.valid = false;
      return TickResult::kIntegrated;
    }
    ++counters_.rejected_jump;
  }
  // 2. From the last accepted sample.
  const double prev[2] = {v_l_, v_r_};
  const Check c =
      check_step(ref_, utime, left, right, counter_bits, have_speed_ ? prev : nullptr, d_l, d_r);
  if (c == Check::kOk) {
    integrate(utime, seconds(ref_.utime, utime), d_l, d_r);
    ref_ = TickRef{true, utime, left, right};
    pending_.valid = false;
    return TickResult::kIntegrated;
  }
  if (c == Check::kAcceleration) {
    held_ = TickRef{true, utime, left, right};
    ++counters_.held;
    return TickResult::kHeld;
  }
  // 3. Too fast from ref_: does it confirm the last too-fast sample as a new reference (a
  //    counter reset)? Only the speed is checked from there.
  if (pending_.valid && utime > pending_.utime &&
      check_step(pending_, utime, left, right, counter_bits, nullptr, d_l, d_r) == Check::kOk) {
    ++counters_.reanchors;
    ref_ = pending_;
    have_speed_ = false;  // the speed before the jump says nothing about after it
    gyro_at_ref_valid_ = gyro_fresh(ref_.utime);
    gyro_angle_at_ref_ = gyro_angle_at(ref_.utime);
    integrate(utime, seconds(ref_.utime, utime), d_l, d_r);
    ref_ = TickRef{true, utime, left, right};
    pending_.valid = false;
    return TickResult::kReanchored;
  }
  pending_ = TickRef{true, utime, left, right};
  ++counters_.rejected_jump;
  return TickResult::kRejectedJump;
}

void WheelOdometry::integrate(std::int64_t utime, double dt, double d_l, double d_r) noexcept {
  const double b = config_.track_width;
  const double ds = 0.5 * (d_r + d_l);
  const double dth_w = (d_r - d_l) / b;
  const double q_r = config_.right_wheel_variance_per_metre * std::abs(d_r);
  const double q_l = config_.left_wheel_variance_per_metre * std::abs(d_l);
  const double var_w = (q_r + q_l) / (b * b);
  const bool stationary =
      d_l == 0.0 && d_r == 0.0 && (!have_speed_ || (v_l_ == 0.0 && v_r_ == 0.0));

  // Gyro bias random walk over the step.
  bias_var_ += config_.gyro_bias_random_walk * config_.gyro_bias_random_walk * dt;
  double w = 0.0, var_g = 0.0, dth = dth_w;
  const bool fresh = gyro_fresh(utime);
  const double g_now = gyro_angle_at(utime);
  if (fresh && gyro_at_ref_valid_) {
    const double raw = g_now - gyro_angle_at_ref_;
    const double sg2 = config_.gyro_noise_density * config_.gyro_noise_density;
    if (stationary) {
      // Zero-velocity update of the bias: z = mean raw rate, R = sigma_g^2 / dt.
      const double r = sg2 / dt;
      const double k = bias_var_ / (bias_var_ + r);
      bias_ += k * (raw / dt - bias_);
      bias_var_ *= 1.0 - k;
      ++counters_.bias_updates;
    }
    // The bias error is the same in every step: weighted as correlated over the horizon.
    var_g = sg2 * dt + bias_var_ * config_.gyro_bias_horizon * dt;
    w = var_w / (var_w + var_g);
    dth = (1.0 - w) * dth_w + w * (raw - bias_ * dt);
    ++counters_.steps_with_gyro;
  }
  gyro_at_ref_valid_ = fresh;
  gyro_angle_at_ref_ = g_now;

  // Exact arc (chord c = ds * sinc(dth / 2) along the mean heading).
  const double h = 0.5 * dth;
  double s = 1.0, sd = 0.0;
  sinc_and_derivative(h, s, sd);
  const double c = ds * s;
  const double phi = state_.theta + h;
  const double cphi = std::cos(phi), sphi = std::sin(phi);

  // Covariance: F_p P F_p^T + (F_u G) Q (F_u G)^T.
  Eigen::Matrix3d fp = Eigen::Matrix3d::Identity();
  fp(0, 2) = -c * sphi;
  fp(1, 2) = c * cphi;
  Eigen::Matrix<double, 3, 2> fu;
  const double dc_dth = 0.5 * ds * sd;
  fu << s * cphi, dc_dth * cphi - 0.5 * c * sphi,  //
      s * sphi, dc_dth * sphi + 0.5 * c * cphi,    //
      0.0, 1.0;
  Eigen::Matrix<double, 2, 3> g;
  g << 0.5, 0.5, 0.0,  //
      (1.0 - w) / b, -(1.0 - w) / b, w;
  const Eigen::Matrix3d j = fu * g;
  const Eigen::Vector3d q(q_r, q_l, var_g);
  state_.cov = fp * state_.cov * fp.transpose() + j * q.asDiagonal() * j.transpose();

  state_.x += c * cphi;
  state_.y += c * sphi;
  state_.theta = wrap_angle(state_.theta + dth);
  state_.utime = utime;
  state_.v = ds / dt;
  state_.omega = dth / dt;
  v_l_ = d_l / dt;
  v_r_ = d_r / dt;
  have_speed_ = true;
  ++counters_.steps;
}

GyroResult WheelOdometry::add_gyro(std::int64_t utime, double yaw_rate) noexcept {
  ++counters_.gyro;
  if (!std::isfinite(yaw_rate)) {
    ++counters_.gyro_rejected_nonfinite;
    return GyroResult::kRejectedNonFinite;
  }
  if (gyro_valid_ && utime <= gyro_utime_) {
    ++counters_.gyro_rejected_time;
    return GyroResult::kRejectedTime;
  }
  if (!(std::abs(yaw_rate) <= config_.max_yaw_rate)) {
    ++counters_.gyro_rejected_spike;
    return GyroResult::kRejectedSpike;
  }
  const double dt = gyro_valid_ ? static_cast<double>(utime - gyro_utime_) * kUsToS : 0.0;
  const bool continuous = gyro_valid_ && dt <= config_.gyro_timeout;
  if (continuous && !(std::abs(yaw_rate - gyro_rate_) <=
                      config_.max_yaw_acceleration * dt + config_.yaw_rate_noise_step)) {
    ++counters_.gyro_rejected_spike;
    return GyroResult::kRejectedSpike;
  }
  if (continuous) {
    gyro_angle_ += 0.5 * (yaw_rate + gyro_rate_) * dt;  // trapezoid
  } else if (gyro_valid_) {
    // After a gap, the angle continues from the last rate's extrapolation to the new sample
    // (the heading of a tick step spanning the gap does not use the gyro: gyro_fresh()).
    gyro_angle_ = gyro_angle_at(utime);
  }
  gyro_utime_ = utime;
  gyro_rate_ = yaw_rate;
  gyro_valid_ = true;
  return GyroResult::kAccepted;
}

}  // namespace sextant::wheel_odometry
