#pragma once
// A colour model: a 3D GMM of ball colours over one colour space, optionally a GMM of background
// colours, and the threshold on the per-pixel score above which a pixel counts as ball:
//   score(x) = log p_ball(x)                      (one-class model)
//   score(x) = log p_ball(x) - log p_background(x) (two-class: the log-likelihood ratio, the Bayes
//                                                   test; threshold = log of the prior odds)
// (The text file format lives with tools/color_training.)
#include "sextant/ball_detector/color_space.hpp"
#include "sextant/gmm/gaussian_mixture.hpp"

namespace sextant::ball_detector {

struct ColorModel {
  ColorSpace space = ColorSpace::kRgb;
  gmm::GaussianMixture<3> mixture;
  bool has_background = false;
  gmm::GaussianMixture<3> background;  // used only when has_background
  // Score [nats; densities over the colour space's 0..255 units] at or above which a pixel is
  // foreground. The training tool picks it from the training pixels' score quantile.
  double threshold = -15.0;

  [[nodiscard]] double log_likelihood_rgb(double r, double g, double b) const noexcept {
    const Eigen::Vector3d c = convert_rgb(space, r, g, b);
    const double l = mixture.log_pdf(c);
    return has_background ? l - background.log_pdf(c) : l;
  }
};

}  // namespace sextant::ball_detector
