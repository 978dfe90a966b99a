#pragma once
// Expectation-maximisation for a D-dimensional Gaussian mixture (Bishop 2006, section 9.2.2).
//   E step:  log r_nk = log w_k + log N(x_n; mu_k, Sigma_k) - lse_j(log w_j + log N(x_n; mu_j,
//   Sigma_j))
//            (eq. 9.23 in the log domain; log N through the inverse Cholesky factor L_k^-1)
//   M step:  N_k = sum_n r_nk,  w_k = N_k / N,  mu_k = (1/N_k) sum_n r_nk x_n,
//            Sigma_k = (1/N_k) sum_n r_nk (x_n - mu_k)(x_n - mu_k)^T + lambda I   (eqs. 9.24-9.26;
//            lambda = EmConfig::regularization; diagonal models keep the diagonal only)
// Initialisation: k-means++ seeding (Arthur & Vassilvitskii 2007) from the trainer's seeded
// generator, 10 Lloyd iterations, then per-cluster moments (the global covariance for clusters of
// fewer than D + 1 points). Several restarts keep the best log-likelihood; BIC = -2 LL + p ln N.
//
// Storage (responsibilities K x N, distances N) is allocated at construction from EmConfig; fit(),
// e_step() and m_step() never allocate and never throw. Samples are the columns of a D x N matrix.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "sextant/gmm/em_config.hpp"
#include "sextant/gmm/gaussian_mixture.hpp"

namespace sextant::gmm {

enum class FitStatus { kOk, kTooFewSamples, kTooManySamples, kNonFiniteSample, kDegenerate };

template <int D>
struct FitResult {
  FitStatus status = FitStatus::kDegenerate;
  GaussianMixture<D> model;
  double log_likelihood = -std::numeric_limits<double>::infinity();  // sum over samples [nats]
  double mean_log_likelihood = -std::numeric_limits<double>::infinity();
  double bic = std::numeric_limits<double>::infinity();
  int iterations = 0;  // M steps of the winning restart
  int restart = -1;    // index of the winning restart
  bool converged = false;
  [[nodiscard]] bool ok() const noexcept { return status == FitStatus::kOk; }
};

template <int D>
class EmTrainer {
 public:
  using Vector = Eigen::Matrix<double, D, 1>;
  using Matrix = Eigen::Matrix<double, D, D>;
  using Samples = Eigen::Matrix<double, D, Eigen::Dynamic>;
  using SamplesRef = Eigen::Ref<const Samples>;

  // cfg.validate() must be "" (misuse otherwise).
  explicit EmTrainer(const EmConfig& cfg)
      : cfg_(cfg),
        resp_(cfg.max_components, static_cast<Eigen::Index>(cfg.max_samples)),
        dist_(cfg.max_samples),
        rng_(cfg.seed) {}

  [[nodiscard]] const EmConfig& config() const noexcept { return cfg_; }

  // Fits cfg.components (or k) components with restarts. Deterministic for cfg.seed.
  [[nodiscard]] FitResult<D> fit(const SamplesRef& x) noexcept { return fit(x, cfg_.components); }
  [[nodiscard]] FitResult<D> fit(const SamplesRef& x, int k) noexcept {
    FitResult<D> res;
    const Eigen::Index n = x.cols();
    if (k < 1 || k > cfg_.max_components || n < k || n < 2) {
      res.status = FitStatus::kTooFewSamples;
      return res;
    }
    if (static_cast<std::size_t>(n) > cfg_.max_samples) {
      res.status = FitStatus::kTooManySamples;
      return res;
    }
    if (!x.allFinite()) {
      res.status = FitStatus::kNonFiniteSample;
      return res;
    }
    rng_.seed(cfg_.seed);
    std::array<double, kMaxComponents> best_w{};
    std::array<Vector, kMaxComponents> best_mu;
    std::array<Matrix, kMaxComponents> best_cov;
    for (int r = 0; r < cfg_.restarts; ++r) {
      if (!initialise(x, k)) continue;
      double ll = e_step(x);
      int it = 0;
      bool conv = false;
      while (it < cfg_.max_iterations) {
        m_step(x);
        ++it;
        const double next = e_step(x);
        const double change = std::abs(next - ll) / static_cast<double>(n);
        ll = next;
        if (change <= cfg_.tolerance * std::abs(ll / static_cast<double>(n))) {
          conv = true;
          break;
        }
      }
      if (std::isfinite(ll) && ll > res.log_likelihood) {
        res.log_likelihood = ll;
        res.iterations = it;
        res.restart = r;
        res.converged = conv;
        best_w = w_;
        best_mu = mu_;
        best_cov = cov_;
      }
    }
    if (res.restart < 0 || !res.model.set(k, best_w, best_mu, best_cov)) {
      res.status = FitStatus::kDegenerate;
      return res;
    }
    res.mean_log_likelihood = res.log_likelihood / static_cast<double>(n);
    res.bic = -2.0 * res.log_likelihood +
              mixture_parameter_count(k, D, cfg_.covariance) * std::log(static_cast<double>(n));
    res.status = FitStatus::kOk;
    return res;
  }

  // --- Low-level steps (also used to compare with other EM implementations from one start) ---

  // Sets the current parameters; false if a covariance is not SPD or k is out of range.
  template <typename Weights, typename Means, typename Covs>
  [[nodiscard]] bool set_parameters(int k, const Weights& w, const Means& mu,
                                    const Covs& cov) noexcept {
    if (k < 1 || k > cfg_.max_components) return false;
    k_ = k;
    for (int i = 0; i < k; ++i) {
      w_[i] = w[i];
      mu_[i] = mu[i];
      cov_[i] = cov[i];
      if (!precompute(i)) return false;
    }
    return true;
  }

  // E step over the first x.cols() samples (<= max_samples, checked by the caller); returns the
  // total log-likelihood sum_n log p(x_n) of the current parameters.
  double e_step(const SamplesRef& x) noexcept {
    const Eigen::Index n = x.cols();
    double ll = 0.0;
    for (Eigen::Index s = 0; s < n; ++s) {
      const Vector xs = x.col(s);
      double* r = resp_.data() + s * resp_.rows();
      double m = -std::numeric_limits<double>::infinity();
      for (int k = 0; k < k_; ++k) {
        const Vector y = linv_[k] * (xs - mu_[k]);
        r[k] = log_coef_[k] - 0.5 * y.squaredNorm();
        m = r[k] > m ? r[k] : m;
      }
      double sum = 0.0;
      for (int k = 0; k < k_; ++k) {
        r[k] = std::exp(r[k] - m);
        sum += r[k];
      }
      const double inv = 1.0 / sum;
      for (int k = 0; k < k_; ++k) r[k] *= inv;
      ll += m + std::log(sum);
    }
    return ll - 0.5 * D * std::log(2.0 * std::numbers::pi) * static_cast<double>(n);
  }

  // M step from the responsibilities of the last e_step() on the same samples. A component whose
  // N_k is below 1e-12 N or whose new covariance is not SPD keeps its previous parameters (counted
  // in degenerate_updates()).
  void m_step(const SamplesRef& x) noexcept {
    const Eigen::Index n = x.cols();
    std::array<double, kMaxComponents> nk{};
    std::array<Vector, kMaxComponents> sx;
    for (int k = 0; k < k_; ++k) sx[k].setZero();
    for (Eigen::Index s = 0; s < n; ++s) {
      const double* r = resp_.data() + s * resp_.rows();
      const Vector xs = x.col(s);
      for (int k = 0; k < k_; ++k) {
        nk[k] += r[k];
        sx[k] += r[k] * xs;
      }
    }
    std::array<Vector, kMaxComponents> mu;
    std::array<Matrix, kMaxComponents> sxx;
    for (int k = 0; k < k_; ++k) {
      mu[k] = sx[k] / nk[k];
      sxx[k].setZero();
    }
    for (Eigen::Index s = 0; s < n; ++s) {
      const double* r = resp_.data() + s * resp_.rows();
      const Vector xs = x.col(s);
      for (int k = 0; k < k_; ++k) {
        const Vector d = xs - mu[k];
        if (cfg_.covariance == CovarianceType::kFull) {
          sxx[k].noalias() += (r[k] * d) * d.transpose();
        } else {
          sxx[k].diagonal() += r[k] * d.cwiseAbs2();
        }
      }
    }
    for (int k = 0; k < k_; ++k) {
      if (!(nk[k] > 1e-12 * static_cast<double>(n))) {
        ++degenerate_;
        continue;
      }
      const Vector old_mu = mu_[k];
      const Matrix old_cov = cov_[k];
      const double old_w = w_[k];
      w_[k] = nk[k] / static_cast<double>(n);
      mu_[k] = mu[k];
      cov_[k] = sxx[k] / nk[k];
      cov_[k].diagonal().array() += cfg_.regularization;
      if (!precompute(k)) {
        ++degenerate_;
        w_[k] = old_w;
        mu_[k] = old_mu;
        cov_[k] = old_cov;
        (void)precompute(k);
      }
    }
  }

  [[nodiscard]] int components() const noexcept { return k_; }
  [[nodiscard]] double weight(int k) const noexcept { return w_[k]; }
  [[nodiscard]] const Vector& mean(int k) const noexcept { return mu_[k]; }
  [[nodiscard]] const Matrix& covariance(int k) const noexcept { return cov_[k]; }
  // Responsibility r_nk of the last e_step().
  [[nodiscard]] double responsibility(Eigen::Index n, int k) const noexcept { return resp_(k, n); }
  [[nodiscard]] std::int64_t degenerate_updates() const noexcept { return degenerate_; }

 private:
  // log_coef_k = log w_k - 0.5 log det Sigma_k (the -D/2 log 2 pi is added once per sample)
  [[nodiscard]] bool precompute(int k) noexcept {
    if (!cov_[k].allFinite() || !mu_[k].allFinite() || !(w_[k] > 0.0)) return false;
    Eigen::LLT<Matrix> llt(cov_[k]);
    if (llt.info() != Eigen::Success) return false;
    const Matrix l = llt.matrixL();
    double logdet = 0.0;
    for (int i = 0; i < D; ++i) {
      if (!(l(i, i) > 0.0)) return false;
      logdet += 2.0 * std::log(l(i, i));
    }
    linv_[k] = l.template triangularView<Eigen::Lower>().solve(Matrix::Identity());
    log_coef_[k] = std::log(w_[k]) - 0.5 * logdet;
    return true;
  }

  // k-means++ seeding + Lloyd iterations + per-cluster moments -> current parameters.
  [[nodiscard]] bool initialise(const SamplesRef& x, int k) noexcept {
    const Eigen::Index n = x.cols();
    Vector gmean = Vector::Zero();
    for (Eigen::Index s = 0; s < n; ++s) gmean += x.col(s);
    gmean /= static_cast<double>(n);
    Matrix gcov = Matrix::Zero();
    for (Eigen::Index s = 0; s < n; ++s)
      gcov.noalias() += (x.col(s) - gmean) * (x.col(s) - gmean).transpose();
    gcov /= static_cast<double>(n);
    if (cfg_.covariance == CovarianceType::kDiagonal) gcov = Matrix(gcov.diagonal().asDiagonal());
    gcov.diagonal().array() += cfg_.regularization;

    std::array<Vector, kMaxComponents> c;
    std::uniform_int_distribution<Eigen::Index> pick(0, n - 1);
    c[0] = x.col(pick(rng_));
    for (Eigen::Index s = 0; s < n; ++s) dist_[s] = (x.col(s) - c[0]).squaredNorm();
    for (int j = 1; j < k; ++j) {
      double total = 0.0;
      for (Eigen::Index s = 0; s < n; ++s) total += dist_[s];
      Eigen::Index chosen = pick(rng_);
      if (total > 0.0) {
        double u = std::uniform_real_distribution<double>(0.0, total)(rng_);
        for (Eigen::Index s = 0; s < n; ++s) {
          u -= dist_[s];
          if (u <= 0.0) {
            chosen = s;
            break;
          }
        }
      }
      c[j] = x.col(chosen);
      for (Eigen::Index s = 0; s < n; ++s)
        dist_[s] = std::min(dist_[s], (x.col(s) - c[j]).squaredNorm());
    }
    // Lloyd iterations; the assignment is kept in dist_ (as a component index).
    std::array<double, kMaxComponents> cnt{};
    for (int it = 0; it < 10; ++it) {
      std::array<Vector, kMaxComponents> sum;
      for (int j = 0; j < k; ++j) {
        sum[j].setZero();
        cnt[j] = 0.0;
      }
      for (Eigen::Index s = 0; s < n; ++s) {
        int best = 0;
        double bd = std::numeric_limits<double>::infinity();
        for (int j = 0; j < k; ++j) {
          const double d2 = (x.col(s) - c[j]).squaredNorm();
          if (d2 < bd) {
            bd = d2;
            best = j;
          }
        }
        dist_[s] = best;
        sum[best] += x.col(s);
        cnt[best] += 1.0;
      }
      for (int j = 0; j < k; ++j)
        if (cnt[j] > 0) c[j] = sum[j] / cnt[j];
    }
    std::array<Matrix, kMaxComponents> cov;
    for (int j = 0; j < k; ++j) cov[j].setZero();
    for (Eigen::Index s = 0; s < n; ++s) {
      const int j = static_cast<int>(dist_[s]);
      cov[j].noalias() += (x.col(s) - c[j]) * (x.col(s) - c[j]).transpose();
    }
    k_ = k;
    for (int j = 0; j < k; ++j) {
      w_[j] = std::max(cnt[j], 1.0) / static_cast<double>(n);
      mu_[j] = c[j];
      if (cnt[j] > D) {
        cov_[j] = cov[j] / cnt[j];
        if (cfg_.covariance == CovarianceType::kDiagonal)
          cov_[j] = Matrix(cov_[j].diagonal().asDiagonal());
        cov_[j].diagonal().array() += cfg_.regularization;
      } else {
        cov_[j] = gcov;
      }
      if (!precompute(j)) {
        cov_[j] = gcov;
        if (!precompute(j)) return false;
      }
    }
    double wsum = 0.0;
    for (int j = 0; j < k; ++j) wsum += w_[j];
    for (int j = 0; j < k; ++j) {
      w_[j] /= wsum;
      (void)precompute(j);
    }
    return true;
  }

  EmConfig cfg_;
  Eigen::MatrixXd resp_;      // max_components x max_samples, column s = sample s
  std::vector<double> dist_;  // max_samples
  std::mt19937_64 rng_;
  int k_ = 0;
  std::array<double, kMaxComponents> w_{};
  std::array<Vector, kMaxComponents> mu_;
  std::array<Matrix, kMaxComponents> cov_;
  std::array<Matrix, kMaxComponents> linv_;
  std::array<double, kMaxComponents> log_coef_{};
  std::int64_t degenerate_ = 0;
};

}  // namespace sextant::gmm
