#include "sextant/wheel_odometry/wheel_odometry_config.hpp"

#include <cmath>

namespace sextant::wheel_odometry {

std::string WheelOdometryConfig::validate() const {
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!pos(ticks_per_revolution)) return "ticks_per_revolution must be finite and > 0";
  if (!pos(left_wheel_radius)) return "left_wheel_radius must be finite and > 0";
  if (!pos(right_wheel_radius)) return "right_wheel_radius must be finite and > 0";
  if (!pos(track_width)) return "track_width must be finite and > 0";
  if (!nonneg(left_wheel_variance_per_metre))
    return "left_wheel_variance_per_metre must be finite and >= 0";
  if (!nonneg(right_wheel_variance_per_metre))
    return "right_wheel_variance_per_metre must be finite and >= 0";
  if (!pos(gyro_noise_density)) return "gyro_noise_density must be finite and > 0";
  if (!nonneg(gyro_bias_random_walk)) return "gyro_bias_random_walk must be finite and >= 0";
  if (!nonneg(gyro_initial_bias_sigma)) return "gyro_initial_bias_sigma must be finite and >= 0";
  if (!nonneg(gyro_bias_horizon)) return "gyro_bias_horizon must be finite and >= 0";
  if (!pos(gyro_timeout)) return "gyro_timeout must be finite and > 0";
  if (!pos(max_wheel_speed)) return "max_wheel_speed must be finite and > 0";
  if (!pos(max_wheel_acceleration)) return "max_wheel_acceleration must be finite and > 0";
  if (!pos(max_yaw_rate)) return "max_yaw_rate must be finite and > 0";
  if (!pos(max_yaw_acceleration)) return "max_yaw_acceleration must be finite and > 0";
  if (!nonneg(yaw_rate_noise_step)) return "yaw_rate_noise_step must be finite and >= 0";
  return "";
}

}  // namespace sextant::wheel_odometry
