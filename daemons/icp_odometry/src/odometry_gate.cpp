#include "sextant/icp_odometry/odometry_gate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sextant::icp_odometry {

void OdometryGate::rates(const StampedPose2& a, const StampedPose2& b, double& speed,
                         double& yaw_rate, double& dt) const noexcept {
  dt = std::max(static_cast<double>(b.utime - a.utime) * 1e-6, config_.min_dt);
  speed = std::hypot(b.x - a.x, b.y - a.y) / dt;
  yaw_rate = std::abs(std::remainder(b.theta - a.theta, 2.0 * std::numbers::pi)) / dt;
}

GateVerdict OdometryGate::check(const StampedPose2& s) noexcept {
  if (!have_last_) {
    have_last_ = true;
    last_ = s;
    return GateVerdict::kAccepted;
  }
  double v = 0.0, w = 0.0, dt = 0.0;
  rates(last_, s, v, w, dt);
  // Written so that NaN (an overflowing hypot) fails every test.
  const bool fast_ok = v <= config_.max_speed && w <= config_.max_yaw_rate;
  // Speeds of samples closer than min_dt are lower bounds only: no acceleration test for them.
  const bool spaced = static_cast<double>(s.utime - last_.utime) * 1e-6 >= config_.min_dt;
  if (fast_ok && (!spaced || !have_speed_ || config_.max_acceleration <= 0.0 ||
                  std::abs(v - speed_) <= config_.max_acceleration * dt)) {
    if (spaced) {
      speed_ = v;
      have_speed_ = true;
    }
    last_ = s;
    have_pending_ = false;
    return GateVerdict::kAccepted;
  }
  if (have_pending_) {
    rates(pending_, s, v, w, dt);
    if (v <= config_.max_speed && w <= config_.max_yaw_rate) {
      last_ = s;
      speed_ = v;
      have_speed_ = true;
      have_pending_ = false;
      return GateVerdict::kReanchored;
    }
  }
  pending_ = s;
  have_pending_ = true;
  return GateVerdict::kRejected;
}

}  // namespace sextant::icp_odometry
