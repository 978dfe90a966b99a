#pragma once
// Consistency of published motion covariances against a reference trajectory: the normalised
// estimation error squared (NEES) of the relative motion between consecutive reference poses.
// The per-scan motions d_k (previous_T_current) and their covariances C_k (right increments
// [x, y, theta] in the current frame) between two reference scans are composed,
//   T <- T d_k,  C <- Ad(d_k^-1) C Ad(d_k^-1)^T + C_k,
// and the error e = (x, y, theta) of T^-1 G (G the reference's relative motion) gives
// NEES = e^T C^-1 e, chi^2 with 3 dof for a consistent covariance.
#include <Eigen/Geometry>
#include <cstddef>
#include <span>
#include <vector>

namespace sextant::icp_tools {

struct NeesSummary {
  std::size_t steps = 0;  // reference steps with a positive-definite composed covariance
  double mean = 0.0;
  double median = 0.0;
  double below_95 = 0.0;       // fraction of steps with NEES <= chi^2_0.95(3) = 7.815
  double interval_low = 0.0;   // 95 % interval of the mean of `steps` chi^2(3) values:
  double interval_high = 0.0;  //   chi^2_{0.025, 0.975}(3 steps) / steps (Wilson-Hilferty)
  [[nodiscard]] bool consistent() const {
    return steps > 0 && mean >= interval_low && mean <= interval_high;
  }
};

// motions[k], covariances[k]: the k-th processed scan's motion from scan k-1 (k = 0 unused).
// reference[q] is the reference pose at processed scan index[q] (index increasing).
[[nodiscard]] NeesSummary relative_motion_nees(std::span<const Eigen::Isometry2d> motions,
                                               std::span<const Eigen::Matrix3d> covariances,
                                               std::span<const std::size_t> index,
                                               std::span<const Eigen::Isometry2d> reference);

}  // namespace sextant::icp_tools
