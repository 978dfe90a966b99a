#pragma once
// The ground-truth robot: a unicycle (differential drive) following a closed waypoint loop.
// Control law: heading error e to the current waypoint; omega = clamp(k_heading * e,
// +-max_turn_rate); forward speed v = speed * cos(e) when |e| <= 20 deg, else 0 (turn in place
// first, so the robot passes straight through door centres). A waypoint counts as reached
// within `tolerance`. Motion is integrated exactly along circular arcs for constant (v, omega).
#include <Eigen/Core>
#include <vector>

namespace sextant::sim {

struct DriverConfig {
  double speed = 0.5;          // [m/s] cruise speed (indoor service robot pace)
  double max_turn_rate = 1.0;  // [rad/s]
  double k_heading = 2.0;      // [1/s] proportional heading gain
  double tolerance = 0.1;      // [m] waypoint reached radius
};

class UnicycleDriver {
 public:
  // waypoints.size() >= 2. Starts on waypoints[0] facing waypoints[1].
  UnicycleDriver(const DriverConfig& config, std::vector<Eigen::Vector2d> waypoints);

  // Advances by dt [s] (>= 0) with the control computed at the start of the interval.
  void step(double dt);

  [[nodiscard]] const Eigen::Vector3d& pose() const noexcept {
    return pose_;
  }                                                       // x, y [m], theta [rad] in (-pi, pi]
  [[nodiscard]] double v() const noexcept { return v_; }  // [m/s] command of the last step
  [[nodiscard]] double omega() const noexcept { return omega_; }        // [rad/s]
  [[nodiscard]] int laps() const noexcept { return laps_; }             // completed laps
  [[nodiscard]] double distance() const noexcept { return distance_; }  // [m] driven

 private:
  DriverConfig config_;
  std::vector<Eigen::Vector2d> waypoints_;
  std::size_t target_ = 1;
  Eigen::Vector3d pose_;
  double v_ = 0.0, omega_ = 0.0, distance_ = 0.0;
  int laps_ = 0;
};

// Wraps an angle to (-pi, pi].
[[nodiscard]] double wrap_angle(double a) noexcept;

}  // namespace sextant::sim
