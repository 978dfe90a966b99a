#include "transform_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

namespace sextant::icp_tools {

std::string read_transform(const std::string& path, Eigen::Isometry3d& out) {
  std::ifstream in(path);
  if (!in) return path + ": cannot open";
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) {
    if (!(in >> m(i / 4, i % 4)))
      return path + ": value " + std::to_string(i + 1) + " of 16 missing or not a number";
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 ||
      r.determinant() <= 0.0)
    return path + ": the rotation block is not a rotation";
  out = Eigen::Isometry3d::Identity();
  // Re-orthonormalise the printed (rounded) rotation.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  out.linear() = svd.matrixU() * svd.matrixV().transpose();
  out.translation() = m.topRightCorner<3, 1>();
  return "";
}

PoseError pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::Isometry3d d = a.inverse() * b;
  const double c = std::clamp((d.linear().trace() - 1.0) * 0.5, -1.0, 1.0);
  return {d.translation().norm(), std::acos(c)};
}

}  // namespace sextant::icp_tools
