#pragma once
// Low-variance (systematic) resampling (Probabilistic Robotics, table 4.4): one uniform draw
// r in [0, 1/M), then the M pointers r + m/M, m = 0..M-1, each select the particle whose
// cumulative normalised weight interval contains it.
#include <cstddef>
#include <span>

namespace sextant::particle_filter {

// weights: non-negative, not necessarily normalised (sum > 0). u0 in [0, 1): the single draw,
// scaled by 1/M inside. Writes out.size() indices into `out`. Returns false (out untouched) if
// the weights sum to zero or are not finite.
[[nodiscard]] bool systematic_resample(std::span<const double> weights, double u0,
                                       std::span<std::size_t> out) noexcept;

}  // namespace sextant::particle_filter
