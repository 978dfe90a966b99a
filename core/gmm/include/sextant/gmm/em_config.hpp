#pragma once
// Configuration of the EM trainer. Storage (responsibilities, k-means++ distances) is sized from
// max_samples and max_components at construction.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "sextant/gmm/gaussian_mixture.hpp"

namespace sextant::gmm {

struct EmConfig {
  // Largest sample count fit() accepts: 1e6 covers the synthetic benchmark and ~3 full frames of
  // 640x480 labelled pixels. Responsibilities take max_samples * max_components doubles.
  std::size_t max_samples = 1'000'000;
  // Largest K (<= kMaxComponents); 8 is plenty for a colour model chosen by BIC.
  int max_components = 8;
  // K used by fit().
  int components = 3;
  CovarianceType covariance = CovarianceType::kFull;
  // EM iterations per restart (one E step + one M step each); OpenCV's EM default is 100.
  int max_iterations = 100;
  // Stop when |mean log-likelihood change| <= tolerance * |mean log-likelihood| (scikit-learn
  // stops at an absolute 1e-3 on the mean; relative 1e-8 is tighter for 8-bit colours).
  double tolerance = 1e-8;
  // Added to every covariance diagonal in the M step [unit^2]: keeps components of quantised
  // colours (integers, possibly constant in one channel) positive definite. 1e-3 is far below the
  // 1/12 variance of integer rounding.
  double regularization = 1e-3;
  // Independent k-means++ initialisations; the best final log-likelihood wins.
  int restarts = 3;
  // Seed of the trainer's own generator (k-means++ draws).
  std::uint64_t seed = 1;

  [[nodiscard]] std::string validate() const {
    if (max_samples < 1) return "max_samples must be >= 1";
    if (max_components < 1 || max_components > kMaxComponents)
      return "max_components must be in [1, " + std::to_string(kMaxComponents) + "]";
    if (components < 1 || components > max_components)
      return "components must be in [1, max_components]";
    if (max_iterations < 1) return "max_iterations must be >= 1";
    if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) return "tolerance must be >= 0";
    if (!(regularization >= 0.0) || !std::isfinite(regularization))
      return "regularization must be >= 0";
    if (restarts < 1) return "restarts must be >= 1";
    return "";
  }
};

}  // namespace sextant::gmm
