#pragma once
// The odometry daemon's one pipeline: wheel_ticks_t (+ imu_rates_t) in, odometry2d_t out,
// through sextant::wheel_odometry::WheelOdometry (equations and gate in wheel_odometry.hpp).
//  * Each tick sample the core accepts (first sample, integrated step, re-anchor) publishes one
//    odometry2d_t stamped with the sample's utime: pose of base_frame in odom_frame, v, omega,
//    and the propagated covariance. A rejected sample (time not increasing, counter width
//    outside [8, 64], implausible speed) is counted as dropped on ticks-in; a sample held for
//    an implausible speed change publishes nothing until the next sample decides it.
//  * IMU samples (use_imu): gyro[2] is the yaw rate; non-finite, spiking or out-of-order
//    samples are counted as dropped on imu-in.
//  * Status detail: the core's counters and the gyro bias estimate. State RUNNING once a tick
//    sample was accepted.
// Allocation-free per message after the first (the output strings are set once).
#include <sextant/imu_rates_t.hpp>
#include <sextant/odometry2d_t.hpp>
#include <sextant/wheel_ticks_t.hpp>
#include <string>

#include "sextant/odometry/odometry_config.hpp"
#include "sextant/runtime/daemon.hpp"
#include "sextant/wheel_odometry/wheel_odometry.hpp"

namespace sextant::odometry {

// The core's state as an odometry2d_t (frames are left as they are in `out`).
void to_message(const wheel_odometry::OdometryState& state, sextant::odometry2d_t& out) noexcept;

class OdometryPipeline {
 public:
  // `config` must be valid (config.validate() == ""); it must outlive the pipeline.
  explicit OdometryPipeline(const OdometryConfig& config);

  // Subscribes the inputs, creates the output and the status detail (after configure()).
  void attach(runtime::Daemon& daemon);

  runtime::Outcome on_ticks(const sextant::wheel_ticks_t& msg);
  runtime::Outcome on_imu(const sextant::imu_rates_t& msg);
  // Appends "key=value ..." counters to `out`.
  void detail(std::string& out) const;

  [[nodiscard]] const wheel_odometry::WheelOdometry& core() const noexcept { return core_; }

 private:
  const OdometryConfig& config_;
  wheel_odometry::WheelOdometry core_;
  runtime::Daemon* daemon_ = nullptr;
  runtime::Publisher<sextant::odometry2d_t> odom_pub_;
  sextant::odometry2d_t out_{};
};

}  // namespace sextant::odometry
