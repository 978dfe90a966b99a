#pragma once
// Rauch-Tung-Striebel fixed-interval smoother (Rauch, Tung & Striebel 1965; Sarkka 2013, eq. 8.6),
// for offline use on a stored forward pass. For k = T-2 .. 0:
//   C_k     = P_{k|k} F_{k+1}^T P_{k+1|k}^{-1}
//   x_{k|T} = x_{k|k} + C_k (x_{k+1|T} - x_{k+1|k})
//   P_{k|T} = P_{k|k} + C_k (P_{k+1|T} - P_{k+1|k}) C_k^T
// Inputs per step k: filtered (x_{k|k}, P_{k|k}), predicted (x_{k|k-1}, P_{k|k-1}) and the F_k
// that produced that prediction (F_0 unused). Outputs go to caller-owned spans of the same length.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <span>

namespace sextant::kalman {

template <int N>
struct RtsStep {
  Eigen::Matrix<double, N, 1> x_filtered, x_predicted;
  Eigen::Matrix<double, N, N> p_filtered, p_predicted, f;
};

// Returns false if the sizes differ or a predicted covariance is not positive definite.
template <int N>
[[nodiscard]] bool rts_smooth(std::span<const RtsStep<N>> steps,
                              std::span<Eigen::Matrix<double, N, 1>> x_smoothed,
                              std::span<Eigen::Matrix<double, N, N>> p_smoothed) noexcept {
  using Mat = Eigen::Matrix<double, N, N>;
  const std::size_t t = steps.size();
  if (x_smoothed.size() != t || p_smoothed.size() != t) return false;
  if (t == 0) return true;
  x_smoothed[t - 1] = steps[t - 1].x_filtered;
  p_smoothed[t - 1] = steps[t - 1].p_filtered;
  for (std::size_t i = t - 1; i-- > 0;) {
    const RtsStep<N>& cur = steps[i];
    const RtsStep<N>& nxt = steps[i + 1];
    Eigen::LLT<Mat> llt(nxt.p_predicted);
    if (llt.info() != Eigen::Success) return false;
    // C = P F^T Ppred^-1  <=>  Ppred C^T = F P  (both symmetric)
    const Mat c = llt.solve(nxt.f * cur.p_filtered).transpose();
    x_smoothed[i] = cur.x_filtered + c * (x_smoothed[i + 1] - nxt.x_predicted);
    p_smoothed[i] = cur.p_filtered + c * (p_smoothed[i + 1] - nxt.p_predicted) * c.transpose();
  }
  return true;
}

}  // namespace sextant::kalman
