#pragma once
// Odometry motion model (Thrun, Burgard, Fox, Probabilistic Robotics, 2005, table 5.6,
// sample_motion_model_odometry): the odometry increment between two scans is decomposed into
// rotation delta_rot1, translation delta_trans, rotation delta_rot2 (eq. 5.33-5.35); each is
// perturbed by zero-mean Gaussian noise whose VARIANCE is
//   rot1:  alpha1 * rot1^2 + alpha2 * trans^2
//   trans: alpha3 * trans^2 + alpha4 * (rot1^2 + rot2^2)
//   rot2:  alpha1 * rot2^2 + alpha2 * trans^2
// (plus the floors min_rotation_std^2 on rot2 and min_translation_std^2 on trans, below)
// and the perturbed motion is applied to each particle (table 5.6, lines 5-10).
#include <random>

#include "sextant/particle_filter/pose2.hpp"

namespace sextant::particle_filter {

struct OdometryMotionNoise {
  // Units [rad^2/rad^2], [rad^2/m^2], [m^2/m^2], [m^2/rad^2]. amcl's defaults are 0.2 each; 0.1
  // tracked the Intel log better (core/particle_filter/README.md).
  double alpha1 = 0.1;  // rotation noise from rotation
  double alpha2 = 0.1;  // rotation noise from translation
  double alpha3 = 0.1;  // translation noise from translation
  double alpha4 = 0.1;  // translation noise from rotation
  // Noise floors added to every sampled increment (variance += floor^2 on rot2 and on trans),
  // for motion the odometry does not see: table 5.6 gives a robot whose odometry stands still
  // no noise at all, yet FR-079's robot turns by 6-16 deg within 0.2-1 s while its odometry
  // reads < 1 deg (scans confirm the turn; 63 such scan pairs). 0, 0 = the textbook model.
  // Defaults with ParticleFilterConfig::update_max_interval 0.5 s (core README):
  // heading RMSE with / without the floors: FR-079 1.46 / 1.79 deg, Intel 0.76 / 0.79 deg, 3
  // seeds each.
  double min_rotation_std = 0.02;     // [rad] (1.15 deg) added to rot2
  double min_translation_std = 0.01;  // [m] added to trans
};

// The rot-trans-rot decomposition of an odometry increment (eq. 5.33-5.35).
struct OdometryDelta {
  double rot1 = 0.0;   // [rad]
  double trans = 0.0;  // [m]
  double rot2 = 0.0;   // [rad]
};

// Below this translation [m] rot1 is undefined (atan2 of ~0): all rotation goes to rot2.
inline constexpr double kMinTranslationForRot1 = 1e-6;

// Decomposes the motion from odometry pose `from` to `to` (both in the odometry frame).
[[nodiscard]] OdometryDelta decompose_odometry(const Pose2& from, const Pose2& to) noexcept;

// Variances (rot1 [rad^2], trans [m^2], rot2 [rad^2]) of table 5.6 for increment d.
struct OdometryDeltaVariance {
  double rot1 = 0.0;
  double trans = 0.0;
  double rot2 = 0.0;
};
[[nodiscard]] OdometryDeltaVariance odometry_delta_variance(const OdometryDelta& d,
                                                            const OdometryMotionNoise& n) noexcept;

// Applies a (perturbed) increment to pose p (table 5.6 lines 8-10).
[[nodiscard]] Pose2 apply_odometry_delta(const Pose2& p, const OdometryDelta& d) noexcept;

// Draws one perturbed increment; `normal` must be a standard normal distribution.
template <class Rng>
[[nodiscard]] OdometryDelta sample_odometry_delta(const OdometryDelta& d,
                                                  const OdometryDeltaVariance& var,
                                                  std::normal_distribution<double>& normal,
                                                  Rng& rng) {
  OdometryDelta s;
  s.rot1 = d.rot1 - std::sqrt(var.rot1) * normal(rng);
  s.trans = d.trans - std::sqrt(var.trans) * normal(rng);
  s.rot2 = d.rot2 - std::sqrt(var.rot2) * normal(rng);
  return s;
}

}  // namespace sextant::particle_filter
