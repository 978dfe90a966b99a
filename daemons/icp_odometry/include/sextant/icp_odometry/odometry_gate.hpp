#pragma once
// Plausibility gate on the wheel odometry that icp-odometry uses as its initial guess (a
// finite but absurd pose, e.g. x = 1e30, would otherwise become the guess of every later scan
// and leave ICP_POSE that far off). With T = max(time since the last accepted sample, min_dt),
// a sample is rejected when its motion from the last accepted one exceeds max_speed * T in
// translation or max_yaw_rate * T in heading, or when it is at least min_dt after the last
// accepted sample and its speed (translation / T) differs from the previous such step's by
// more than max_acceleration * T (when max_acceleration > 0). The floor min_dt keeps bunched log
// stamps (intel.clf's ODOM records 0.1 ms apart carry 20 ms of motion) from looking like 200 m/s;
// for samples closer than min_dt the bounds are correspondingly lenient and the acceleration is not
// tested. A rejected sample that the next sample confirms (plausible from it, speed and yaw rate
// only) is a new reference: the odometry was reset or jumped for good. The caller then forgets the
// odometry before it (OdometryBuffer::clear()), so no guess spans the jump.
// Non-finite values and time order are checked by OdometryBuffer::push(), before the gate.
#include <cstdint>

#include "sextant/icp_odometry/odometry_buffer.hpp"

namespace sextant::icp_odometry {

struct OdometryGateConfig {
  // 3 m/s: 2.5 times a Pioneer 3-DX's top speed (1.2 m/s); 6 rad/s: above its 300 deg/s
  // (5.2 rad/s).
  double max_speed = 3.0;     // [m/s]
  double max_yaw_rate = 6.0;  // [rad/s]
  // [m/s^2], 0 = no acceleration test (the default): logged stamps jitter. On the intel.clf
  // slice of tests/icp_daemon/test_icp_daemon_intel.cpp the laser-line odometry's speed between
  // consecutive records swings between 0.1 and 1.2 m/s, and 10 m/s^2 (1 g) would drop 11 of
  // 500 good samples. Set it for sensors with trustworthy stamps.
  double max_acceleration = 0.0;
  // [s] 0.05 s: as odom_min_baseline (half of a 10 Hz odometry period).
  double min_dt = 0.05;
};

enum class GateVerdict : std::uint8_t {
  kAccepted,    // plausible from the last accepted sample (or the first one)
  kRejected,    // implausible: drop it
  kReanchored,  // confirms the previous rejected sample: a new reference (clear the history)
};

class OdometryGate {
 public:
  explicit OdometryGate(const OdometryGateConfig& config) : config_(config) {}
  // `s` must be finite and after the last sample given.
  [[nodiscard]] GateVerdict check(const StampedPose2& s) noexcept;
  // Forgets the reference (after a time jump: the next sample starts a new time base).
  void reset() noexcept { have_last_ = have_speed_ = have_pending_ = false; }

 private:
  // Speed [m/s] and yaw rate [rad/s] from a to b over max(dt, min_dt).
  void rates(const StampedPose2& a, const StampedPose2& b, double& speed, double& yaw_rate,
             double& dt) const noexcept;
  OdometryGateConfig config_;
  bool have_last_ = false, have_speed_ = false, have_pending_ = false;
  StampedPose2 last_{}, pending_{};
  double speed_ = 0.0;  // [m/s] of the last accepted step
};

}  // namespace sextant::icp_odometry
