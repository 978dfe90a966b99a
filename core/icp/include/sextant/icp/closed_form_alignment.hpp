#pragma once
// Closed-form weighted least-squares rigid alignment (Arun et al. 1987 / Kabsch, with the
// reflection guard of Umeyama 1991, eq. 39-40):
//   minimise  sum_i w_i |R p_i + t - q_i|^2
//   mu_p, mu_q = weighted centroids,  S = sum_i w_i (q_i - mu_q)(p_i - mu_p)^T = U Sigma V^T
//   R = U diag(1, .., 1, det(U V^T)) V^T,   t = mu_q - R mu_p.
// 2D needs no SVD: R(theta) maximises tr(R^T S) = cos(theta) (S00 + S11) + sin(theta) (S10 - S01),
// so theta = atan2(S10 - S01, S00 + S11) exactly, always a proper rotation.
// 3D: fixed-size SVD, no allocation.
#include <Eigen/SVD>
#include <cmath>
#include <cstddef>
#include <span>

#include "sextant/icp/rigid_types.hpp"

namespace sextant::icp {

// Accumulates the weighted sums incrementally so callers need no correspondence buffers.
template <int D>
class ClosedFormAlignment {
 public:
  void add(const Vec<D>& p, const Vec<D>& q, double w) {
    // Shifted sums around the first point keep the cross-covariance accurate for clouds far
    // from the origin (huge coordinates): S = sum w (q-q0)(p-p0)^T - W (mu_q-q0)(mu_p-p0)^T.
    if (weight_ == 0.0) {
      p0_ = p;
      q0_ = q;
    }
    const Vec<D> dp = p - p0_, dq = q - q0_;
    weight_ += w;
    sum_p_ += w * dp;
    sum_q_ += w * dq;
    sum_qp_ += w * dq * dp.transpose();
    ++count_;
  }
  [[nodiscard]] std::size_t count() const noexcept { return count_; }
  [[nodiscard]] double weight() const noexcept { return weight_; }

  // target_T_source minimising the weighted squared error; false if the total weight is zero.
  [[nodiscard]] bool solve(Isometry<D>& out) const {
    if (!(weight_ > 0.0)) return false;
    const Vec<D> mp = sum_p_ / weight_, mq = sum_q_ / weight_;  // relative to p0_, q0_
    const Mat<D> s = sum_qp_ - weight_ * mq * mp.transpose();
    Mat<D> r;
    if constexpr (D == 2) {
      r = Eigen::Rotation2D<double>(std::atan2(s(1, 0) - s(0, 1), s(0, 0) + s(1, 1)))
              .toRotationMatrix();
    } else {
      const Eigen::JacobiSVD<Mat<D>> svd(s, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Mat<D> diag = Mat<D>::Identity();
      if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0)
        diag(D - 1, D - 1) = -1.0;
      r = svd.matrixU() * diag * svd.matrixV().transpose();
    }
    out = Isometry<D>::Identity();
    out.linear() = r;
    out.translation() = (q0_ + mq) - r * (p0_ + mp);
    return true;
  }

 private:
  Vec<D> p0_ = Vec<D>::Zero(), q0_ = Vec<D>::Zero();
  Vec<D> sum_p_ = Vec<D>::Zero(), sum_q_ = Vec<D>::Zero();
  Mat<D> sum_qp_ = Mat<D>::Zero();
  double weight_ = 0.0;
  std::size_t count_ = 0;
};

// Convenience wrapper over paired spans (weights optional: empty = all 1).
template <int D>
[[nodiscard]] bool align_closed_form(std::span<const Vec<D>> source, std::span<const Vec<D>> target,
                                     std::span<const double> weights, Isometry<D>& out) {
  if (source.size() != target.size() || (!weights.empty() && weights.size() != source.size()))
    return false;
  ClosedFormAlignment<D> acc;
  for (std::size_t i = 0; i < source.size(); ++i)
    acc.add(source[i], target[i], weights.empty() ? 1.0 : weights[i]);
  return acc.solve(out);
}

}  // namespace sextant::icp
