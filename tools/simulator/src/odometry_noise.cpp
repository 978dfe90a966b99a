#include "sextant/sim/odometry_noise.hpp"

#include <cmath>

#include "sextant/sim/unicycle_driver.hpp"

namespace sextant::sim {

std::string OdometryNoise::validate() const {
  const double a[4] = {alpha1, alpha2, alpha3, alpha4};
  for (int i = 0; i < 4; ++i)
    if (!(std::isfinite(a[i]) && a[i] >= 0.0))
      return "field 'alpha" + std::to_string(i + 1) + "' must be finite and >= 0";
  return "";
}

RtrMotion decompose_motion(const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept {
  RtrMotion m;
  const double dx = b.x() - a.x(), dy = b.y() - a.y();
  m.trans = std::hypot(dx, dy);
  m.rot1 = m.trans < 1e-6 ? 0.0 : wrap_angle(std::atan2(dy, dx) - a.z());
  m.rot2 = wrap_angle(b.z() - a.z() - m.rot1);
  return m;
}

Eigen::Vector3d rtr_variances(const OdometryNoise& n, const RtrMotion& m) noexcept {
  const double r1 = m.rot1 * m.rot1, t = m.trans * m.trans, r2 = m.rot2 * m.rot2;
  return {n.alpha1 * r1 + n.alpha2 * t, n.alpha3 * t + n.alpha4 * r1 + n.alpha4 * r2,
          n.alpha1 * r2 + n.alpha2 * t};
}

RtrMotion sample_noisy_motion(const OdometryNoise& noise, const RtrMotion& truth,
                              RandomStream& rng) noexcept {
  const Eigen::Vector3d var = rtr_variances(noise, truth);
  RtrMotion out;
  out.rot1 = truth.rot1 - rng.normal(std::sqrt(var[0]));
  out.trans = truth.trans - rng.normal(std::sqrt(var[1]));
  out.rot2 = truth.rot2 - rng.normal(std::sqrt(var[2]));
  return out;
}

Eigen::Vector3d compose_motion(const Eigen::Vector3d& p, const RtrMotion& m) noexcept {
  return {p.x() + m.trans * std::cos(p.z() + m.rot1), p.y() + m.trans * std::sin(p.z() + m.rot1),
          wrap_angle(p.z() + m.rot1 + m.rot2)};
}

}  // namespace sextant::sim
