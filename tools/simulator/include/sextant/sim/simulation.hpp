#pragma once
// The simulation loop: a robot drives a waypoint loop in a ground-truth map and produces,
// on one timeline starting at start_utime:
//   truth_channel (sextant::pose2d_t, frame map_frame, child base_frame): the exact pose at
//     every distinct odometry or scan time (so every scan has a ground-truth pose with its utime);
//   odom_channel (sextant::odometry2d_t, frame odom_frame): noisy wheel odometry at odom_rate,
//     starting at (0, 0, 0) at start_utime (odom frame = the robot's start pose);
//   lidar_channel (sextant::laser_scan_t, frame laser_frame): ray-cast scans at scan_rate;
//   ticks_channel (sextant::wheel_ticks_t, frame base_frame): wheel encoder counts at
//     encoders.rate, when encoders.enabled (wheel_sensors.hpp);
//   imu_channel (sextant::imu_rates_t, frame imu_frame, level in base_frame): gyro yaw rate in
//     gyro[2] at gyro.rate, when gyro.enabled.
// Event k of a stream is at start_utime + round(k * 1e6 / rate) us; at equal times the order is
// truth, odometry, scan, ticks, IMU. The robot is integrated in sub-steps of at most 5 ms between
// events. Same config and seed -> the same events, byte for byte.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sextant/grid_raycast/grid_raycaster.hpp"
#include "sextant/io/grid_map.hpp"
#include "sextant/sim/lidar_model.hpp"
#include "sextant/sim/odometry_noise.hpp"
#include "sextant/sim/unicycle_driver.hpp"
#include "sextant/sim/wheel_sensors.hpp"

namespace sextant::sim {

struct SimConfig {
  std::uint64_t seed = 1;
  std::int64_t start_utime =
      1'700'000'000'000'000;  // [us] 2023-11-14 22:13:20 UTC: a plausible Unix time
  // Stopping: the first reached of these (0 = not used); at least one must be set.
  double duration = 0.0;      // [s]
  int laps = 1;               // complete waypoint loops
  double distance = 0.0;      // [m] driven
  double odom_rate = 50.0;    // [Hz] typical wheel odometry
  double scan_rate = 10.0;    // [Hz] typical 2D lidar
  double start_still = 0.0;   // [s] the robot stands still this long before it drives
  double corrupt_prob = 0.0;  // probability that an odometry or scan payload is garbled on the wire
  DriverConfig driver;
  OdometryNoise odom_noise;
  LidarConfig lidar;
  WheelEncoderSim encoders;
  GyroSim gyro;
  grid_raycast::RaycastConfig raycast;
  std::string lidar_channel = "LIDAR_FRONT";
  std::string odom_channel = "ODOMETRY";
  std::string truth_channel = "GROUND_TRUTH";
  std::string ticks_channel = "WHEEL_TICKS";
  std::string imu_channel = "IMU";
  std::string imu_frame = "imu_link";
  std::string laser_frame = "laser_front";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  std::string map_frame = "map";

  // "" or the offending field.
  [[nodiscard]] std::string validate() const;
};

// Receives every encoded message in timeline order. Returns "" or an error (stops the run).
class EventSink {
 public:
  virtual ~EventSink() = default;
  virtual std::string write(std::int64_t utime, const std::string& channel,
                            const std::vector<std::uint8_t>& payload) = 0;
};

struct TruthSample {
  std::int64_t utime = 0;         // [us]
  Eigen::Vector3d pose{0, 0, 0};  // base_link in map: x, y [m], theta [rad]
};

struct SimStats {
  std::int64_t truth_messages = 0, odom_messages = 0, scan_messages = 0, corrupted_messages = 0;
  std::int64_t tick_messages = 0, imu_messages = 0;
  std::int64_t poses_in_obstacles = 0;  // truth samples inside an occupied cell (bad waypoints)
  double sim_seconds = 0.0, distance = 0.0;
  int laps = 0;
  LidarCounters lidar;
  Eigen::Vector3d final_truth{0, 0, 0}, final_odom{0, 0, 0};
};

// Progress: fraction done in [0, 1] (the furthest of the active stopping conditions).
using ProgressFn = std::function<void(double fraction, const SimStats& so_far)>;

// Runs the whole simulation. `truth` (optional) receives every ground-truth sample.
// Returns "" or an error naming the field or the problem (e.g. the start pose in a wall).
[[nodiscard]] std::string run_simulation(const SimConfig& config, const map_io::GridMap& map,
                                         const std::vector<Eigen::Vector2d>& waypoints,
                                         EventSink& sink, SimStats& stats,
                                         std::vector<TruthSample>* truth = nullptr,
                                         const ProgressFn& progress = {});

}  // namespace sextant::sim
