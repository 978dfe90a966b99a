#pragma once
// Numerically stable log(sum_i exp(a_i)): shift by the maximum so no term overflows,
//   lse(a) = m + log(sum_i exp(a_i - m)),  m = max_i a_i.
// An empty input or all -inf gives -inf.
#include <cmath>
#include <limits>
#include <span>

namespace sextant::gaussian {

[[nodiscard]] inline double log_sum_exp(std::span<const double> a) noexcept {
  double m = -std::numeric_limits<double>::infinity();
  for (double v : a) m = v > m ? v : m;
  if (!std::isfinite(m)) return m;
  double s = 0.0;
  for (double v : a) s += std::exp(v - m);
  return m + std::log(s);
}

}  // namespace sextant::gaussian
