#pragma once
// A planar pose (x [m], y [m], theta [rad]) and the SE(2) operations the filter needs.
#include <cmath>

namespace sextant::particle_filter {

struct Pose2 {
  double x = 0.0;      // [m]
  double y = 0.0;      // [m]
  double theta = 0.0;  // [rad] counter-clockwise from +x

  [[nodiscard]] bool finite() const noexcept {
    return std::isfinite(x) && std::isfinite(y) && std::isfinite(theta);
  }
};

// Wraps an angle to (-pi, pi].
[[nodiscard]] inline double wrap_angle(double a) noexcept {
  constexpr double kPi = 3.14159265358979323846;
  if (a > -kPi && a <= kPi) return a;      // the common case, without the libm call
  if (a > -3.0 * kPi && a <= 3.0 * kPi) {  // one turn off (sums of two wrapped angles)
    a += a > 0.0 ? -2.0 * kPi : 2.0 * kPi;
    if (a > -kPi && a <= kPi) return a;
  }
  a = std::remainder(a, 2.0 * kPi);  // [-pi, pi]; NaN/inf stay non-finite
  return a <= -kPi ? a + 2.0 * kPi : a;
}

// a (+) b: b expressed in a's frame, composed into a's parent frame.
[[nodiscard]] inline Pose2 compose(const Pose2& a, const Pose2& b) noexcept {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrap_angle(a.theta + b.theta)};
}

// a^-1 (+) b: b relative to a.
[[nodiscard]] inline Pose2 between(const Pose2& a, const Pose2& b) noexcept {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  const double dx = b.x - a.x, dy = b.y - a.y;
  return {c * dx + s * dy, -s * dx + c * dy, wrap_angle(b.theta - a.theta)};
}

}  // namespace sextant::particle_filter
