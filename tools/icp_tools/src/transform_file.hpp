#pragma once
// Reads a 4x4 homogeneous transform written as 16 whitespace-separated numbers (row-major),
// e.g. ../shared/data/pointclouds/velodyne_pair/T_target_source.txt.
#include <Eigen/Geometry>
#include <string>

namespace sextant::icp_tools {

// "" on success, else "<file>: <what>".
[[nodiscard]] std::string read_transform(const std::string& path, Eigen::Isometry3d& out);

// Translation distance [m] and rotation angle [rad] of a^-1 * b.
struct PoseError {
  double translation = 0.0;
  double rotation = 0.0;
};
[[nodiscard]] PoseError pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

}  // namespace sextant::icp_tools
