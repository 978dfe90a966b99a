#pragma once
// Least-squares maps from image pixels (u, v) to plane positions (x, y):
//   affine:      [x y]^T = A [u v 1]^T                    (6 parameters, linear least squares)
//   homography:  [x y 1]^T ~ H [u v 1]^T                  (8 parameters, normalised DLT,
//                Hartley & Zisserman 2003, algorithm 4.2)
// Residuals are Euclidean distances in the plane units. The decompositions are OpenCV's
// precompiled SVD (cv::solve / cv::SVD::solveZ), not Eigen templates: instantiating
// ColPivHouseholderQR and JacobiSVD on dynamic matrices here costs ~2 min of compiling under ASan.
#include <Eigen/Core>
#include <vector>

namespace sextant::track_render {

struct PlaneFit {
  Eigen::Matrix3d h = Eigen::Matrix3d::Identity();  // affine: last row (0 0 1)
  double rms = 0.0, max = 0.0;
  bool ok = false;
};

[[nodiscard]] PlaneFit fit_affine(const std::vector<Eigen::Vector2d>& uv,
                                  const std::vector<Eigen::Vector2d>& xy);
[[nodiscard]] PlaneFit fit_homography(const std::vector<Eigen::Vector2d>& uv,
                                      const std::vector<Eigen::Vector2d>& xy);

}  // namespace sextant::track_render
