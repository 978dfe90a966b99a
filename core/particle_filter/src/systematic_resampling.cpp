#include "sextant/particle_filter/systematic_resampling.hpp"

#include <cmath>

namespace sextant::particle_filter {

bool systematic_resample(std::span<const double> weights, double u0,
                         std::span<std::size_t> out) noexcept {
  if (weights.empty() || out.empty()) return false;
  double total = 0.0;
  for (double w : weights) total += w;
  if (!(total > 0.0) || !std::isfinite(total)) return false;
  const double m = static_cast<double>(out.size());
  const double step = total / m;  // pointers spaced by 1/M in normalised weight
  double target = u0 * step;
  std::size_t i = 0;
  double cumulative = weights[0];
  for (std::size_t k = 0; k < out.size(); ++k) {
    while (target > cumulative && i + 1 < weights.size()) {
      ++i;
      cumulative += weights[i];
    }
    out[k] = i;
    target += step;
  }
  return true;
}

}  // namespace sextant::particle_filter
