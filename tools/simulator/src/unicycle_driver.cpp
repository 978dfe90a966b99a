#include "sextant/sim/unicycle_driver.hpp"

#include <algorithm>
#include <cmath>

namespace sextant::sim {

double wrap_angle(double a) noexcept {
  a = std::remainder(a, 2.0 * M_PI);  // [-pi, pi]
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

UnicycleDriver::UnicycleDriver(const DriverConfig& config, std::vector<Eigen::Vector2d> waypoints)
    : config_(config), waypoints_(std::move(waypoints)) {
  const Eigen::Vector2d d = waypoints_[1] - waypoints_[0];
  pose_ = Eigen::Vector3d(waypoints_[0].x(), waypoints_[0].y(), std::atan2(d.y(), d.x()));
}

void UnicycleDriver::step(double dt) {
  if (dt <= 0.0) return;
  // Advance the target past every waypoint already within tolerance.
  for (std::size_t guard = 0; guard < waypoints_.size(); ++guard) {
    if ((waypoints_[target_] - pose_.head<2>()).norm() > config_.tolerance) break;
    if (target_ == 0) ++laps_;
    target_ = (target_ + 1) % waypoints_.size();
  }
  const Eigen::Vector2d d = waypoints_[target_] - pose_.head<2>();
  const double e = wrap_angle(std::atan2(d.y(), d.x()) - pose_.z());
  omega_ = std::clamp(config_.k_heading * e, -config_.max_turn_rate, config_.max_turn_rate);
  constexpr double kDriveCone = 20.0 * M_PI / 180.0;
  v_ = std::abs(e) <= kDriveCone ? config_.speed * std::cos(e) : 0.0;
  // Do not overshoot the waypoint within one step.
  v_ = std::min(v_, d.norm() / dt);
  // Exact unicycle integration for constant (v, omega) over dt (circular arc).
  const double th = pose_.z();
  if (std::abs(omega_) > 1e-9) {
    const double r = v_ / omega_;
    pose_.x() += r * (std::sin(th + omega_ * dt) - std::sin(th));
    pose_.y() += r * (-std::cos(th + omega_ * dt) + std::cos(th));
  } else {
    pose_.x() += v_ * dt * std::cos(th);
    pose_.y() += v_ * dt * std::sin(th);
  }
  pose_.z() = wrap_angle(th + omega_ * dt);
  distance_ += v_ * dt;
}

}  // namespace sextant::sim
