#include "plane_fit.hpp"

#include <cmath>

namespace sextant::track_render {
namespace {

void residuals(PlaneFit& f, const std::vector<Eigen::Vector2d>& uv, const std::vector<Eigen::Vector2d>& xy) {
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

}  // namespace

PlaneFit fit_affine(const std::vector<Eigen::Vector2d>& uv, const std::vector<Eigen::Vector2d>& xy) {
  PlaneFit f;
  const auto n = static_cast<Eigen::Index>(uv.size());
  if (n < 3 || uv.size() != xy.size()) return f;
  Eigen::MatrixXd a(n, 3);
  Eigen::MatrixXd b(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    a.row(i) << uv[i](0), uv[i](1), 1.0;
    b.row(i) << xy[i](0), xy[i](1);
  }
  const Eigen::MatrixXd sol = a.colPivHouseholderQr().solve(b);  // 3 x 2
  f.h.topRows<2>() = sol.transpose();
  f.ok = true;
  residuals(f, uv, xy);
  return f;
}

PlaneFit fit_homography(const std::vector<Eigen::Vector2d>& uv, const std::vector<Eigen::Vector2d>& xy) {
  PlaneFit f;
  const auto n = static_cast<Eigen::Index>(uv.size());
  if (n < 4 || uv.size() != xy.size()) return f;
  const Eigen::Matrix3d tu = normaliser(uv), tx = normaliser(xy);
  Eigen::MatrixXd a(2 * n, 9);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p = tu * Eigen::Vector3d(uv[i](0), uv[i](1), 1.0);
    const Eigen::Vector3d q = tx * Eigen::Vector3d(xy[i](0), xy[i](1), 1.0);
    a.row(2 * i) << 0, 0, 0, -p.transpose(), q(1) * p.transpose();
    a.row(2 * i + 1) << p.transpose(), 0, 0, 0, -q(0) * p.transpose();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d hn;
  hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  f.h = tx.inverse() * hn * tu;
  f.h /= f.h(2, 2);
  f.ok = f.h.allFinite();
  if (f.ok) residuals(f, uv, xy);
  return f;
}

}  // namespace sextant::track_render
