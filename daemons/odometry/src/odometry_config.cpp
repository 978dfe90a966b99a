#include "sextant/odometry/odometry_config.hpp"

#include <algorithm>

namespace sextant::odometry {

std::string OdometryConfig::validate() const {
  if (ticks_in == odom_out) return "odom-out: must differ from ticks-in";
  if (use_imu && imu_in == ticks_in) return "imu-in: must differ from ticks-in";
  if (use_imu && imu_in == odom_out) return "imu-in: must differ from odom-out";
  std::string err = core.validate();
  // The core names its field (track_width); the user typed the parameter (track-width).
  const std::size_t end = std::min(err.find(' '), err.size());
  std::replace(err.begin(), err.begin() + static_cast<std::ptrdiff_t>(end), '_', '-');
  return err;
}

void add_odometry_params(io::ParamTable& p, OdometryConfig& c) {
  wheel_odometry::WheelOdometryConfig& k = c.core;
  constexpr double kBig = 1e9;  // the core's validate() holds the real bounds
  p.add_channel("ticks-in", "wheel encoder counts (sextant::wheel_ticks_t)", &c.ticks_in);
  p.add_channel("imu-in", "IMU rates (sextant::imu_rates_t), yaw rate = gyro[2]", &c.imu_in);
  p.add("use-imu", "fuse the gyro yaw rate for the heading when IMU samples arrive", &c.use_imu);
  p.add_channel("odom-out", "odometry (sextant::odometry2d_t), one per accepted tick sample",
                &c.odom_out);
  p.add("odom-frame", "frame of the published poses", &c.odom_frame);
  p.add("base-frame", "child_frame of the published poses", &c.base_frame);
  p.add("ticks-per-revolution", "encoder counts per wheel revolution", &k.ticks_per_revolution, 0.0,
        kBig);
  p.add("left-wheel-radius", "left wheel radius [m]", &k.left_wheel_radius, 0.0, kBig);
  p.add("right-wheel-radius", "right wheel radius [m]", &k.right_wheel_radius, 0.0, kBig);
  p.add("track-width", "distance between the wheels [m]", &k.track_width, 0.0, kBig);
  p.add("left-wheel-variance-per-metre", "left wheel travel variance per metre travelled [m^2/m]",
        &k.left_wheel_variance_per_metre, 0.0, kBig);
  p.add("right-wheel-variance-per-metre", "right wheel travel variance per metre travelled [m^2/m]",
        &k.right_wheel_variance_per_metre, 0.0, kBig);
  p.add("gyro-noise-density", "gyro rate noise density [rad/s/sqrt(Hz)]", &k.gyro_noise_density,
        0.0, kBig);
  p.add("gyro-bias-random-walk", "gyro bias random walk [rad/s^2/sqrt(Hz)]",
        &k.gyro_bias_random_walk, 0.0, kBig);
  p.add("gyro-initial-bias-sigma", "std dev of the gyro bias at start [rad/s]",
        &k.gyro_initial_bias_sigma, 0.0, kBig);
  p.add("gyro-bias-horizon", "the gyro bias error is weighted as correlated over this [s]",
        &k.gyro_bias_horizon, 0.0, kBig);
  p.add("gyro-timeout", "a gyro sample older than this is not used [s]", &k.gyro_timeout, 0.0,
        kBig);
  p.add("max-wheel-speed", "gate: largest plausible wheel speed [m/s]", &k.max_wheel_speed, 0.0,
        kBig);
  p.add("max-wheel-acceleration", "gate: largest plausible wheel acceleration [m/s^2]",
        &k.max_wheel_acceleration, 0.0, kBig);
  p.add("max-yaw-rate", "gate: largest plausible gyro yaw rate [rad/s]", &k.max_yaw_rate, 0.0,
        kBig);
  p.add("max-yaw-acceleration", "gate: largest plausible yaw acceleration [rad/s^2]",
        &k.max_yaw_acceleration, 0.0, kBig);
  p.add("yaw-rate-noise-step", "gate: yaw-rate step allowed for sample noise [rad/s]",
        &k.yaw_rate_noise_step, 0.0, kBig);
}

}  // namespace sextant::odometry
