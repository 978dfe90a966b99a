#pragma once
// Robust kernels as iteratively-reweighted-least-squares weights w(r) = rho'(r) / r
// (Zhang 1997, "Parameter estimation techniques", table 1), r = residual [m], k = scale [m].
#include <cmath>
#include <cstdint>

namespace sextant::icp {

enum class RobustKernel : std::uint8_t {
  kNone,          // w = 1 (plain least squares)
  kHuber,         // w = 1 if |r| <= k else k / |r|
  kCauchy,        // w = 1 / (1 + (r/k)^2)
  kGemanMcClure,  // w = k^2 / (k + r^2)^2, the form KISS-ICP uses (k = threshold / 3)
};

[[nodiscard]] inline double robust_weight(RobustKernel kernel, double r, double k) {
  switch (kernel) {
    case RobustKernel::kNone:
      return 1.0;
    case RobustKernel::kHuber: {
      const double a = std::abs(r);
      return a <= k ? 1.0 : k / a;
    }
    case RobustKernel::kCauchy: {
      const double u = r / k;
      return 1.0 / (1.0 + u * u);
    }
    case RobustKernel::kGemanMcClure: {
      // rho(r) = (r^2/2) / (sigma + r^2) (KISS-ICP Registration.cpp); w = sigma^2 / (sigma+r^2)^2
      // with sigma = k (scale in metres, as KISS-ICP's kernel = threshold / 3).
      const double s = k + r * r;
      return (k * k) / (s * s);
    }
  }
  return 1.0;
}

}  // namespace sextant::icp
