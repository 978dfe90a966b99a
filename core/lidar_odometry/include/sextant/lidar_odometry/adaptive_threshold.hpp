#pragma once
// KISS-ICP's adaptive correspondence threshold (Vizzo et al. 2023, eq. 3-5):
//   model deviation dT = prediction^-1 * estimate,
//   delta = 2 r_max sin(theta(dT) / 2) + |t(dT)|     (largest point displacement it causes),
//   sigma = sqrt(mean of delta^2 over scans whose predicted motion exceeded min_motion).
// Correspondences are gated at 3 sigma; before any sample, initial_threshold is used.
#include <cmath>
#include <cstddef>

#include "sextant/icp/rigid_types.hpp"

namespace sextant::lidar_odometry {

class AdaptiveThreshold {
 public:
  AdaptiveThreshold(double initial_threshold, double min_motion, double max_range)
      : initial_(initial_threshold), min_motion_(min_motion), max_range_(max_range) {}

  template <int D>
  void update(const sextant::icp::Isometry<D>& predicted_motion,
              const sextant::icp::Isometry<D>& model_deviation) {
    if (predicted_motion.translation().norm() < min_motion_) return;
    const double theta = sextant::icp::rotation_angle<D>(model_deviation.linear());
    const double delta =
        2.0 * max_range_ * std::sin(theta / 2.0) + model_deviation.translation().norm();
    sum_sq_ += delta * delta;
    ++samples_;
  }

  // sigma [m] (initial_threshold / 3 before the first sample, so the gate starts there).
  [[nodiscard]] double sigma() const {
    return samples_ == 0 ? initial_ / 3.0 : std::sqrt(sum_sq_ / static_cast<double>(samples_));
  }
  [[nodiscard]] std::size_t samples() const noexcept { return samples_; }

 private:
  double initial_, min_motion_, max_range_;
  double sum_sq_ = 0.0;
  std::size_t samples_ = 0;
};

}  // namespace sextant::lidar_odometry
