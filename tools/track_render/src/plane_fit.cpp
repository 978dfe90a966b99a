#include "plane_fit.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

namespace sextant::track_render {
namespace {

void residuals(PlaneFit& f, const std::vector<Eigen::Vector2d>& uv,
               const std::vector<Eigen::Vector2d>& xy) {
  double s = 0;
  f.max = 0;
  for (std::size_t i = 0; i < uv.size(); ++i) {
    const Eigen::Vector3d p = f.h * Eigen::Vector3d(uv[i](0), uv[i](1), 1.0);
    const double e = (p.head<2>() / p(2) - xy[i]).norm();
    s += e * e;
    f.max = std::max(f.max, e);
  }
  f.rms = std::sqrt(s / static_cast<double>(uv.size()));
}

// Similarity moving the points' centroid to 0 and their mean distance to sqrt(2).
Eigen::Matrix3d normaliser(const std::vector<Eigen::Vector2d>& p) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& q : p) c += q;
  c /= static_cast<double>(p.size());
  double d = 0;
  for (const auto& q : p) d += (q - c).norm();
  d /= static_cast<double>(p.size());
  const double s = d > 0 ? std::sqrt(2.0) / d : 1.0;
  Eigen::Matrix3d t;
  t << s, 0, -s * c(0), 0, s, -s * c(1), 0, 0, 1;
  return t;
}

// Inverse of a similarity [s 0 tx; 0 s ty; 0 0 1].
Eigen::Matrix3d similarity_inverse(const Eigen::Matrix3d& t) {
  const double s = t(0, 0);
  Eigen::Matrix3d i;
  i << 1 / s, 0, -t(0, 2) / s, 0, 1 / s, -t(1, 2) / s, 0, 0, 1;
  return i;
}

}  // namespace

PlaneFit fit_affine(const std::vector<Eigen::Vector2d>& uv,
                    const std::vector<Eigen::Vector2d>& xy) {
  PlaneFit f;
  const int n = static_cast<int>(uv.size());
  if (n < 3 || uv.size() != xy.size()) return f;
  cv::Mat a(n, 3, CV_64F), b(n, 2, CV_64F), sol;
  for (int i = 0; i < n; ++i) {
    a.at<double>(i, 0) = uv[static_cast<std::size_t>(i)](0);
    a.at<double>(i, 1) = uv[static_cast<std::size_t>(i)](1);
    a.at<double>(i, 2) = 1.0;
    b.at<double>(i, 0) = xy[static_cast<std::size_t>(i)](0);
    b.at<double>(i, 1) = xy[static_cast<std::size_t>(i)](1);
  }
  if (!cv::solve(a, b, sol, cv::DECOMP_SVD)) return f;  // least squares, 3 x 2
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) f.h(r, c) = sol.at<double>(c, r);
  f.ok = f.h.allFinite();
  if (f.ok) residuals(f, uv, xy);
  return f;
}

PlaneFit fit_homography(const std::vector<Eigen::Vector2d>& uv,
                        const std::vector<Eigen::Vector2d>& xy) {
  PlaneFit f;
  const int n = static_cast<int>(uv.size());
  if (n < 4 || uv.size() != xy.size()) return f;
  const Eigen::Matrix3d tu = normaliser(uv), tx = normaliser(xy);
  cv::Mat a = cv::Mat::zeros(2 * n, 9, CV_64F);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Eigen::Vector3d p = tu * Eigen::Vector3d(uv[k](0), uv[k](1), 1.0);
    const Eigen::Vector3d q = tx * Eigen::Vector3d(xy[k](0), xy[k](1), 1.0);
    double* r0 = a.ptr<double>(2 * i);
    double* r1 = a.ptr<double>(2 * i + 1);
    for (int j = 0; j < 3; ++j) {
      r0[3 + j] = -p(j);
      r0[6 + j] = q(1) * p(j);
      r1[j] = p(j);
      r1[6 + j] = -q(0) * p(j);
    }
  }
  cv::Mat h;
  cv::SVD::solveZ(
      a, h);  // unit vector minimising |A h|: the right singular vector of the smallest value
  Eigen::Matrix3d hn;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) hn(r, c) = h.at<double>(3 * r + c);
  f.h = similarity_inverse(tx) * hn * tu;
  f.h /= f.h(2, 2);
  f.ok = f.h.allFinite();
  if (f.ok) residuals(f, uv, xy);
  return f;
}

}  // namespace sextant::track_render
