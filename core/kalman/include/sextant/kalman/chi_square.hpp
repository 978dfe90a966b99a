#pragma once
// Chi-square distribution: CDF through the regularised lower incomplete gamma function
// P(k/2, x/2), quantile by bisection. Used for NIS gates and consistency intervals.
// P(a, x) by its power series for x < a + 1 and by the Lentz continued fraction for Q = 1 - P
// otherwise (the textbook split, e.g. Abramowitz & Stegun 6.5.29 and 6.5.31).
#include <cmath>
#include <limits>

namespace sextant::kalman {

[[nodiscard]] inline double regularized_gamma_p(double a, double x) noexcept {
  if (!(a > 0.0) || !(x >= 0.0)) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return 0.0;
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return sum * std::exp(log_prefix);
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return 1.0 - std::exp(log_prefix) * h;
}

// P(X <= x) for X ~ chi2(dof).
[[nodiscard]] inline double chi_square_cdf(double x, double dof) noexcept {
  return regularized_gamma_p(0.5 * dof, 0.5 * x);
}

// x with chi_square_cdf(x, dof) = p, p in (0, 1); bisection to 1e-12 relative.
[[nodiscard]] inline double chi_square_quantile(double p, double dof) noexcept {
  if (!(p > 0.0 && p < 1.0) || !(dof > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  double lo = 0.0, hi = dof + 10.0 * std::sqrt(2.0 * dof) + 100.0;
  while (chi_square_cdf(hi, dof) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi_square_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace sextant::kalman
