#include "sextant/particle_filter/motion_model.hpp"

#include <cmath>

namespace sextant::particle_filter {

OdometryDelta decompose_odometry(const Pose2& from, const Pose2& to) noexcept {
  OdometryDelta d;
  const double dx = to.x - from.x, dy = to.y - from.y;
  d.trans = std::hypot(dx, dy);  // eq. 5.34
  d.rot1 = d.trans < kMinTranslationForRot1
               ? 0.0
               : wrap_angle(std::atan2(dy, dx) - from.theta);  // eq. 5.33
  d.rot2 = wrap_angle(to.theta - from.theta - d.rot1);         // eq. 5.35
  return d;
}

OdometryDeltaVariance odometry_delta_variance(const OdometryDelta& d,
                                              const OdometryMotionNoise& n) noexcept {
  // A robot backing up has rot1 ~ +-pi; the noise should scale with the small turn it really made
  // (the same treatment as ROS amcl's odometry model), so use the smaller of rot and rot - pi.
  constexpr double kPi = 3.14159265358979323846;
  const double r1 = std::min(std::abs(d.rot1), std::abs(wrap_angle(d.rot1 - kPi)));
  const double r2 = std::min(std::abs(d.rot2), std::abs(wrap_angle(d.rot2 - kPi)));
  const double t2 = d.trans * d.trans;
  OdometryDeltaVariance v;
  v.rot1 = n.alpha1 * r1 * r1 + n.alpha2 * t2;
  v.trans = n.alpha3 * t2 + n.alpha4 * (r1 * r1 + r2 * r2);
  v.rot2 = n.alpha1 * r2 * r2 + n.alpha2 * t2 + n.min_rotation_std * n.min_rotation_std;
  v.trans += n.min_translation_std * n.min_translation_std;
  return v;
}

Pose2 apply_odometry_delta(const Pose2& p, const OdometryDelta& d) noexcept {
  const double h = p.theta + d.rot1;
  return {p.x + d.trans * std::cos(h), p.y + d.trans * std::sin(h), wrap_angle(h + d.rot2)};
}

}  // namespace sextant::particle_filter
