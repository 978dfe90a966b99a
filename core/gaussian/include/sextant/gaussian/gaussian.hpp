#pragma once
// Multivariate Gaussian N(mu, Sigma) of fixed dimension D, evaluated through the Cholesky factor
// Sigma = L L^T (never an explicit inverse):
//   maha(x)   = |L^{-1} (x - mu)|^2
//   log N(x)  = -0.5 * (D log(2 pi) + log det Sigma + maha(x)),  log det Sigma = 2 sum_i log L_ii
// Fixed-size Eigen storage: no heap allocation anywhere in this class.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace sextant::gaussian {

template <int D>
class Gaussian {
  static_assert(D > 0, "fixed, positive dimension");

 public:
  using Vector = Eigen::Matrix<double, D, 1>;
  using Matrix = Eigen::Matrix<double, D, D>;

  Gaussian() { (void)set(Vector::Zero(), Matrix::Identity()); }

  // Sets the parameters. Returns false (and leaves the model unchanged) if the covariance is not
  // symmetric positive definite or anything is non-finite.
  [[nodiscard]] bool set(const Vector& mean, const Matrix& cov) noexcept {
    if (!mean.allFinite() || !cov.allFinite()) return false;
    Eigen::LLT<Matrix> llt(cov);
    if (llt.info() != Eigen::Success) return false;
    const Matrix l = llt.matrixL();
    double logdet = 0.0;
    for (int i = 0; i < D; ++i) {
      if (!(l(i, i) > 0.0)) return false;
      logdet += 2.0 * std::log(l(i, i));
    }
    mean_ = mean;
    cov_ = cov;
    l_ = l;
    log_det_ = logdet;
    log_norm_ = -0.5 * (D * std::log(2.0 * std::numbers::pi) + logdet);
    return true;
  }

  [[nodiscard]] const Vector& mean() const noexcept { return mean_; }
  [[nodiscard]] const Matrix& covariance() const noexcept { return cov_; }
  [[nodiscard]] const Matrix& cholesky_l() const noexcept { return l_; }
  [[nodiscard]] double log_det() const noexcept { return log_det_; }
  // -0.5 (D log 2pi + log det Sigma): the log-density at the mean.
  [[nodiscard]] double log_normaliser() const noexcept { return log_norm_; }

  [[nodiscard]] double mahalanobis_squared(const Vector& x) const noexcept {
    const Vector y = l_.template triangularView<Eigen::Lower>().solve(x - mean_);
    return y.squaredNorm();
  }
  [[nodiscard]] double mahalanobis(const Vector& x) const noexcept {
    return std::sqrt(mahalanobis_squared(x));
  }
  [[nodiscard]] double log_pdf(const Vector& x) const noexcept {
    return log_norm_ - 0.5 * mahalanobis_squared(x);
  }
  [[nodiscard]] double pdf(const Vector& x) const noexcept { return std::exp(log_pdf(x)); }

 private:
  Vector mean_;
  Matrix cov_;
  Matrix l_;
  double log_det_ = 0.0;
  double log_norm_ = 0.0;
};

template <int D>
struct GaussianFit {
  typename Gaussian<D>::Vector mean;
  typename Gaussian<D>::Matrix covariance;
  bool ok = false;  // false: no samples, non-finite data or singular covariance
};

// MLE from the columns of `samples` (D x N): mu = (1/N) sum x_i,
// Sigma = (1/N) sum (x_i - mu)(x_i - mu)^T (the biased ML estimate), two passes.
template <int D, typename Derived>
[[nodiscard]] GaussianFit<D> fit_gaussian(const Eigen::MatrixBase<Derived>& samples) noexcept {
  static_assert(Derived::RowsAtCompileTime == D, "samples are D x N columns");
  GaussianFit<D> r;
  const Eigen::Index n = samples.cols();
  r.mean.setZero();
  r.covariance.setZero();
  if (n == 0) return r;
  for (Eigen::Index i = 0; i < n; ++i) r.mean += samples.col(i);
  r.mean /= static_cast<double>(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const typename Gaussian<D>::Vector d = samples.col(i) - r.mean;
    r.covariance.noalias() += d * d.transpose();
  }
  r.covariance /= static_cast<double>(n);
  Gaussian<D> probe;
  r.ok = probe.set(r.mean, r.covariance);
  return r;
}

}  // namespace sextant::gaussian
