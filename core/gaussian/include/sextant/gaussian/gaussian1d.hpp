#pragma once
// Univariate Gaussian N(mean, variance): maximum-likelihood fit and (log-)density.
#include <cmath>
#include <numbers>
#include <span>

namespace sextant::gaussian {

struct Gaussian1D {
  double mean = 0.0;
  double variance = 1.0;  // > 0 for a valid model

  // log N(x; mu, s2) = -0.5 * (log(2 pi s2) + (x - mu)^2 / s2)
  [[nodiscard]] double log_pdf(double x) const noexcept {
    const double d = x - mean;
    return -0.5 * (std::log(2.0 * std::numbers::pi * variance) + d * d / variance);
  }
  [[nodiscard]] double pdf(double x) const noexcept { return std::exp(log_pdf(x)); }
};

struct Gaussian1DFit {
  Gaussian1D model;
  bool ok = false;  // false: fewer than 1 sample, non-finite data or zero variance
};

// MLE: mu = (1/N) sum x_i, s2 = (1/N) sum (x_i - mu)^2 (biased, the ML estimate; two passes for
// numerical stability).
[[nodiscard]] inline Gaussian1DFit fit_gaussian_1d(std::span<const double> x) noexcept {
  Gaussian1DFit r;
  if (x.empty()) return r;
  double s = 0.0;
  for (double v : x) s += v;
  const double mu = s / static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - mu) * (v - mu);
  const double var = ss / static_cast<double>(x.size());
  r.model = {mu, var};
  r.ok = std::isfinite(mu) && std::isfinite(var) && var > 0.0;
  return r;
}

}  // namespace sextant::gaussian
