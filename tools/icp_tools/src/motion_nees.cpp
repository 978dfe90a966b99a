#include "motion_nees.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace sextant::icp_tools {

namespace {

// Ad(T) for right increments [x, y, theta]: T exp(a) = exp(Ad(T) a) T.
Eigen::Matrix3d adjoint(const Eigen::Isometry2d& t) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Identity();
  a.topLeftCorner<2, 2>() = t.linear();
  a(0, 2) = t.translation().y();
  a(1, 2) = -t.translation().x();
  return a;
}

// Wilson-Hilferty: chi^2_p(k) ~ k (1 - 2/(9k) + z_p sqrt(2/(9k)))^3.
double chi2_quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

}  // namespace

NeesSummary relative_motion_nees(std::span<const Eigen::Isometry2d> motions,
                                 std::span<const Eigen::Matrix3d> covariances,
                                 std::span<const std::size_t> index,
                                 std::span<const Eigen::Isometry2d> reference) {
  std::vector<double> nees;
  for (std::size_t q = 1; q < index.size() && q < reference.size(); ++q) {
    const std::size_t p0 = index[q - 1], p1 = index[q];
    if (p1 <= p0 || p1 >= motions.size() || p1 >= covariances.size()) continue;
    Eigen::Isometry2d rel = Eigen::Isometry2d::Identity();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t p = p0 + 1; p <= p1; ++p) {
      const Eigen::Matrix3d ad = adjoint(motions[p].inverse());
      cov = ad * cov * ad.transpose() + covariances[p];
      rel = rel * motions[p];
    }
    const Eigen::Isometry2d err = rel.inverse() * (reference[q - 1].inverse() * reference[q]);
    const Eigen::Vector3d e(err.translation().x(), err.translation().y(),
                            std::atan2(err.linear()(1, 0), err.linear()(0, 0)));
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(cov);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0.0)) continue;
    nees.push_back(e.dot(ldlt.solve(e)));
  }
  NeesSummary s;
  s.steps = nees.size();
  if (nees.empty()) return s;
  const double n = static_cast<double>(nees.size());
  double sum = 0.0, inside = 0.0;
  for (double x : nees) {
    sum += x;
    inside += x <= 7.8147 ? 1.0 : 0.0;
  }
  s.mean = sum / n;
  s.below_95 = inside / n;
  std::nth_element(nees.begin(), nees.begin() + static_cast<std::ptrdiff_t>(nees.size() / 2),
                   nees.end());
  s.median = nees[nees.size() / 2];
  s.interval_low = chi2_quantile(3.0 * n, -1.959964) / n;
  s.interval_high = chi2_quantile(3.0 * n, 1.959964) / n;
  return s;
}

}  // namespace sextant::icp_tools
