#pragma once
// The odometry daemon's configuration: channels, frames, and the wheel-odometry core's config
// (sextant::wheel_odometry::WheelOdometryConfig, whose defaults and their sources are in
// wheel_odometry_config.hpp). One parameter table (add_odometry_params) drives --help, the
// config file and the command line; parameter names are the fields' names in kebab-case.
#include <string>

#include "sextant/io/params.hpp"
#include "sextant/wheel_odometry/wheel_odometry_config.hpp"

namespace sextant::odometry {

struct OdometryConfig {
  // Channels: the simulator's names (tools/simulator) and the consumers' odometry input
  // (daemons/localizer, daemons/icp_odometry read ODOMETRY).
  std::string ticks_in = "WHEEL_TICKS";  // sextant::wheel_ticks_t
  std::string imu_in = "IMU";            // sextant::imu_rates_t; yaw rate = gyro[2]
  bool use_imu = true;                   // fuse the gyro's yaw rate when IMU samples arrive
  std::string odom_out = "ODOMETRY";     // sextant::odometry2d_t, one per accepted tick sample
  std::string odom_frame = "odom";       // frame of the published poses
  std::string base_frame = "base_link";  // child_frame of the published poses
  wheel_odometry::WheelOdometryConfig core;

  // "" or an error naming the parameter (the core's field names in kebab-case).
  [[nodiscard]] std::string validate() const;
};

// Binds every field of `cfg` (which must outlive `params`).
void add_odometry_params(io::ParamTable& params, OdometryConfig& cfg);

}  // namespace sextant::odometry
