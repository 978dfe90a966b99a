#include "sextant/icp/icp_config.hpp"

#include <cmath>

namespace sextant::icp {

std::string IcpConfig::validate() const {
  auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  // 2^26 points: indices stay well inside int32 and the buffers inside a few GiB.
  if (max_points < 1 || max_points > (std::size_t{1} << 26))
    return "max_points must be in [1, 2^26]";
  if (method != IcpMethod::kPointToPoint && method != IcpMethod::kPointToPlane)
    return "method is not a known IcpMethod";
  if (!std::isfinite(max_correspondence_distance) || max_correspondence_distance <= 0.0)
    return "max_correspondence_distance must be finite and > 0";
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!finite_nonneg(translation_epsilon)) return "translation_epsilon must be finite and >= 0";
  if (!finite_nonneg(rotation_epsilon)) return "rotation_epsilon must be finite and >= 0";
  if (kernel != RobustKernel::kNone && kernel != RobustKernel::kHuber &&
      kernel != RobustKernel::kCauchy && kernel != RobustKernel::kGemanMcClure)
    return "kernel is not a known RobustKernel";
  if (!std::isfinite(kernel_scale) || kernel_scale <= 0.0)
    return "kernel_scale must be finite and > 0";
  if (!finite_nonneg(min_range)) return "min_range must be finite and >= 0";
  if (!finite_nonneg(max_range)) return "max_range must be finite and >= 0";
  if (max_range > 0.0 && max_range <= min_range) return "max_range must be 0 (off) or > min_range";
  if (!finite_nonneg(voxel_size)) return "voxel_size must be finite and >= 0";
  if (!std::isfinite(max_abs_coordinate) || max_abs_coordinate <= 0.0 || max_abs_coordinate > 1e12)
    return "max_abs_coordinate must be in (0, 1e12]";
  if (voxel_size > 0.0 && max_abs_coordinate / voxel_size > 1e15)
    return "voxel_size too small for max_abs_coordinate (voxel keys would overflow)";
  if (normal_neighbors < 3 || normal_neighbors > 32) return "normal_neighbors must be in [3, 32]";
  if (!std::isfinite(degeneracy_threshold) || degeneracy_threshold < 0.0 ||
      degeneracy_threshold > 1.0)
    return "degeneracy_threshold must be in [0, 1]";
  if (min_correspondences < 3) return "min_correspondences must be >= 3";
  if (kd_leaf_size < 1 || kd_leaf_size > 256) return "kd_leaf_size must be in [1, 256]";
  if (cached_candidates < 2 || cached_candidates > 32)
    return "cached_candidates must be in [2, 32]";
  if (coarse_stride < 1 || coarse_stride > 1024) return "coarse_stride must be in [1, 1024]";
  if (!finite_nonneg(coarse_translation)) return "coarse_translation must be finite and >= 0";
  if (!finite_nonneg(coarse_rotation)) return "coarse_rotation must be finite and >= 0";
  return "";
}

}  // namespace sextant::icp
