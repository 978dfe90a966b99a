#pragma once
// Wheel-odometry noise: the rotation-translation-rotation model of Thrun, Burgard & Fox,
// Probabilistic Robotics (2005), Table 5.6 (sample_motion_model_odometry), with the variances
// as ROS amcl uses them (the book's sample(b) taken as variance b):
//   d_rot1  = atan2(y' - y, x' - x) - theta,  d_trans = |(x', y') - (x, y)|,  d_rot2 = theta' -
//   theta - d_rot1 d_rot1^  = d_rot1  - N(0, a1 d_rot1^2 + a2 d_trans^2) d_trans^ = d_trans - N(0,
//   a3 d_trans^2 + a4 d_rot1^2 + a4 d_rot2^2) d_rot2^  = d_rot2  - N(0, a1 d_rot2^2 + a2 d_trans^2)
// When d_trans < 1e-6 m (turning on the spot) d_rot1 = 0 and the whole turn is d_rot2.
// Units: a1 [rad^2/rad^2], a2 [rad^2/m^2], a3 [m^2/m^2], a4 [m^2/rad^2].
// The noise is applied to each odometry increment, so for a fixed path the accumulated
// variance falls as the odometry rate rises (variance per step ~ step^2).
#include <Eigen/Core>
#include <string>

#include "sextant/sim/normal_sampler.hpp"

namespace sextant::sim {

struct OdometryNoise {
  // Defaults give visible drift at 50 Hz and 0.5 m/s (about 5 deg of heading per 100 m).
  double alpha1 = 0.01;
  double alpha2 = 0.01;
  double alpha3 = 0.01;
  double alpha4 = 0.001;
  [[nodiscard]] std::string validate() const;  // all finite and >= 0
};

// One relative motion in rotation-translation-rotation form [rad, m, rad].
struct RtrMotion {
  double rot1 = 0.0, trans = 0.0, rot2 = 0.0;
};

// Decomposes the motion from pose a to pose b (x, y, theta) into rot1, trans, rot2.
[[nodiscard]] RtrMotion decompose_motion(const Eigen::Vector3d& a,
                                         const Eigen::Vector3d& b) noexcept;

// The model's variances for a true motion (rot1, trans, rot2 order).
[[nodiscard]] Eigen::Vector3d rtr_variances(const OdometryNoise& noise,
                                            const RtrMotion& m) noexcept;

// Draws a noisy motion from the true one (Table 5.6 lines 2-4).
[[nodiscard]] RtrMotion sample_noisy_motion(const OdometryNoise& noise, const RtrMotion& truth,
                                            RandomStream& rng) noexcept;

// Applies a motion to a pose (Table 5.6 lines 5-7); theta wrapped to (-pi, pi].
[[nodiscard]] Eigen::Vector3d compose_motion(const Eigen::Vector3d& pose,
                                             const RtrMotion& m) noexcept;

}  // namespace sextant::sim
