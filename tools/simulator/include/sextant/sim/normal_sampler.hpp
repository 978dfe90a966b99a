#pragma once
// Seeded random numbers whose sequence is fixed by this file alone (no dependence on the
// standard library's distribution implementations), so a seed gives byte-identical logs
// with any compiler. Engine: std::mt19937_64 (its output sequence is fixed by the standard).
#include <cmath>
#include <cstdint>
#include <random>

namespace sextant::sim {

// SplitMix64 (Steele, Lea & Flood 2014): decorrelates the seeds of the per-source streams.
[[nodiscard]] inline std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

class RandomStream {
 public:
  // stream_id separates independent noise sources drawn from one user seed.
  RandomStream(std::uint64_t seed, std::uint64_t stream_id)
      : engine_(splitmix64(seed ^ splitmix64(stream_id))) {}

  // Uniform in [0, 1), 53 random bits.
  [[nodiscard]] double uniform() noexcept {
    return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  }

  // Zero-mean normal with standard deviation sigma (Box-Muller; the second variate is kept).
  [[nodiscard]] double normal(double sigma) noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return sigma * spare_;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return sigma * r * std::cos(2.0 * M_PI * u2);
  }

  // Uniform integer in [0, n), n > 0.
  [[nodiscard]] std::uint64_t below(std::uint64_t n) noexcept {
    return static_cast<std::uint64_t>(uniform() * static_cast<double>(n)) % n;
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace sextant::sim
