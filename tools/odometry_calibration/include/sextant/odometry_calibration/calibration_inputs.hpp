#pragma once
// The calibration's inputs from logs: encoder counts paired with a reference pose.
//  * LCM event log: wheel_ticks_t on one channel, pose2d_t of the base on another (the
//    simulator's GROUND_TRUTH); counts are unwrapped (modulo 2^counter_bits) and interpolated
//    linearly at each reference time inside the tick stream.
//  * BreezySLAM log: counts per scan, reference = scan-to-map ICP (sextant::lidar_odometry) of
//    the scans, with the laser `laser_x` ahead of the wheel axle; the nominal wheel odometry is
//    the ICP's initial guess.
#include <string>
#include <vector>

#include "sextant/odometry_calibration/breezyslam_log.hpp"
#include "sextant/odometry_calibration/wheel_calibration.hpp"

namespace sextant::odometry_calibration {

[[nodiscard]] std::string samples_from_lcm_log(const std::string& path,
                                               const std::string& ticks_channel,
                                               const std::string& reference_channel,
                                               std::vector<CalibrationSample>& out);

struct IcpReferenceOptions {
  double laser_x = 0.145;  // [m] laser ahead of the wheel axle (BreezySLAM's robot)
  // Nominal parameters for the ICP's initial guess only.
  double ticks_per_revolution = 2000.0, wheel_radius = 0.077, track_width = 0.33;
};

// One sample per record; `registered` receives how many scans ICP registered.
[[nodiscard]] std::string samples_from_breezyslam(const std::vector<BreezySlamRecord>& records,
                                                  const IcpReferenceOptions& options,
                                                  std::vector<CalibrationSample>& out,
                                                  int& registered);

}  // namespace sextant::odometry_calibration
