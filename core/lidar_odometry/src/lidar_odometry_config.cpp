#include "sextant/lidar_odometry/lidar_odometry_config.hpp"

#include <cmath>

namespace sextant::lidar_odometry {

std::string LidarOdometryConfig::validate() const {
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (max_scan_points < 1 || max_scan_points > (std::size_t{1} << 24))
    return "max_scan_points must be in [1, 2^24]";
  if (!std::isfinite(min_range) || min_range < 0.0) return "min_range must be finite and >= 0";
  if (!pos(max_range) || max_range <= min_range) return "max_range must be finite and > min_range";
  if (!pos(voxel_size)) return "voxel_size must be finite and > 0";
  if (!pos(source_voxel_ratio)) return "source_voxel_ratio must be finite and > 0";
  if (!pos(map_voxel_ratio)) return "map_voxel_ratio must be finite and > 0";
  if (max_points_per_voxel < 1 || max_points_per_voxel > 1000)
    return "max_points_per_voxel must be in [1, 1000]";
  if (max_voxels < 1 || max_voxels * max_points_per_voxel > (std::size_t{1} << 26))
    return "max_voxels must be >= 1 with max_voxels * max_points_per_voxel <= 2^26";
  if (!pos(local_map_radius)) return "local_map_radius must be finite and > 0";
  if (!pos(initial_threshold)) return "initial_threshold must be finite and > 0";
  if (!std::isfinite(min_motion) || min_motion < 0.0) return "min_motion must be finite and >= 0";
  if (!pos(min_threshold)) return "min_threshold must be finite and > 0";
  if (method && *method != sextant::icp::IcpMethod::kPointToPoint &&
      *method != sextant::icp::IcpMethod::kPointToPlane)
    return "method is not a known IcpMethod";
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!std::isfinite(convergence_epsilon) || convergence_epsilon < 0.0)
    return "convergence_epsilon must be finite and >= 0";
  if (!std::isfinite(min_inlier_ratio) || min_inlier_ratio < 0.0 || min_inlier_ratio > 1.0)
    return "min_inlier_ratio must be in [0, 1]";
  if (std::isnan(max_correction)) return "max_correction must not be NaN (<= 0 disables the gate)";
  if (std::isnan(max_correction_angle))
    return "max_correction_angle must not be NaN (<= 0 disables the gate)";
  if (!std::isfinite(odometry_translation_noise) || odometry_translation_noise < 0.0)
    return "odometry_translation_noise must be finite and >= 0";
  if (!std::isfinite(odometry_rotation_noise) || odometry_rotation_noise < 0.0)
    return "odometry_rotation_noise must be finite and >= 0";
  if (!std::isfinite(odometry_rotation_per_metre) || odometry_rotation_per_metre < 0.0)
    return "odometry_rotation_per_metre must be finite and >= 0";
  if (!pos(odometry_translation_floor)) return "odometry_translation_floor must be finite and > 0";
  if (!pos(odometry_rotation_floor)) return "odometry_rotation_floor must be finite and > 0";
  if (!pos(scan_covariance_scale)) return "scan_covariance_scale must be finite and > 0";
  if (!pos(covariance_scale)) return "covariance_scale must be finite and > 0";
  return "";
}

}  // namespace sextant::lidar_odometry
