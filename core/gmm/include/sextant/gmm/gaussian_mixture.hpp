#pragma once
// A Gaussian mixture p(x) = sum_k w_k N(x; mu_k, Sigma_k) of fixed dimension D with at most
// kMaxComponents components, stored in fixed-size arrays: evaluating it never allocates.
//   log p(x) = lse_k (log w_k + log N(x; mu_k, Sigma_k))    (log-sum-exp, no underflow)
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>

#include "sextant/gaussian/gaussian.hpp"

namespace sextant::gmm {

inline constexpr int kMaxComponents = 16;

enum class CovarianceType { kFull, kDiagonal };

template <int D>
class GaussianMixture {
 public:
  using Vector = typename gaussian::Gaussian<D>::Vector;
  using Matrix = typename gaussian::Gaussian<D>::Matrix;

  // Replaces all parameters. Returns false (model unchanged) when k is out of [1, kMaxComponents],
  // a weight is not finite and positive, the weights do not sum to 1 (1e-6), or a covariance is
  // not symmetric positive definite.
  template <typename Weights, typename Means, typename Covs>
  [[nodiscard]] bool set(int k, const Weights& w, const Means& mu, const Covs& cov) noexcept {
    if (k < 1 || k > kMaxComponents) return false;
    double sum = 0.0;
    std::array<gaussian::Gaussian<D>, kMaxComponents> comps;
    for (int i = 0; i < k; ++i) {
      if (!(w[i] > 0.0) || !std::isfinite(w[i])) return false;
      if (!comps[i].set(mu[i], cov[i])) return false;
      sum += w[i];
    }
    if (std::abs(sum - 1.0) > 1e-6) return false;
    k_ = k;
    for (int i = 0; i < k; ++i) {
      weights_[i] = w[i];
      log_weights_[i] = std::log(w[i]);
      comps_[i] = comps[i];
    }
    return true;
  }

  [[nodiscard]] int components() const noexcept { return k_; }
  [[nodiscard]] double weight(int i) const noexcept { return weights_[i]; }
  [[nodiscard]] double log_weight(int i) const noexcept { return log_weights_[i]; }
  [[nodiscard]] const gaussian::Gaussian<D>& component(int i) const noexcept { return comps_[i]; }

  // log p(x); -inf never occurs for finite x (each term is finite).
  [[nodiscard]] double log_pdf(const Vector& x) const noexcept {
    std::array<double, kMaxComponents> l;
    double m = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < k_; ++i) {
      l[i] = log_weights_[i] + comps_[i].log_pdf(x);
      m = l[i] > m ? l[i] : m;
    }
    double s = 0.0;
    for (int i = 0; i < k_; ++i) s += std::exp(l[i] - m);
    return m + std::log(s);
  }

 private:
  int k_ = 1;
  std::array<double, kMaxComponents> weights_{1.0};
  std::array<double, kMaxComponents> log_weights_{0.0};
  std::array<gaussian::Gaussian<D>, kMaxComponents> comps_;
};

// Free parameters of a mixture, for BIC: (K - 1) weights + K D means + K D(D+1)/2 (full) or K D
// (diagonal) covariance entries.
[[nodiscard]] constexpr int mixture_parameter_count(int k, int d, CovarianceType t) noexcept {
  return (k - 1) + k * d + k * (t == CovarianceType::kFull ? d * (d + 1) / 2 : d);
}

}  // namespace sextant::gmm
