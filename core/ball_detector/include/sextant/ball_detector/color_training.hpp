#pragma once
// Training a ColorModel from labelled RGB pixels: convert to the colour space, fit a GMM by EM,
// set the threshold to the (1 - recall) quantile of the training pixels' log-likelihoods (so that
// fraction `recall` of the labelled ball pixels pass). Offline: allocates.
#include <Eigen/Core>

#include "sextant/ball_detector/color_model.hpp"
#include "sextant/gmm/em_trainer.hpp"

namespace sextant::ball_detector {

struct ColorTraining {
  ColorModel model;
  gmm::FitResult<3> fit;
};

// rgb: 3 x N, values in [0, 255]. em.max_samples must be >= N. recall in (0, 1].
[[nodiscard]] ColorTraining train_color_model(const Eigen::Matrix<double, 3, Eigen::Dynamic>& rgb,
                                              ColorSpace space, const gmm::EmConfig& em,
                                              double recall);

// Two-class model: ball GMM from `rgb`, background GMM (bg_components) from `background_rgb`
// (e.g. all pixels of the training frames: the ball is a small fraction of them), threshold at
// the (1 - recall) quantile of the ball pixels' log-likelihood ratio. background_fit reports the
// background EM.
struct TwoClassTraining {
  ColorModel model;
  gmm::FitResult<3> fit;
  gmm::FitResult<3> background_fit;
};
[[nodiscard]] TwoClassTraining train_two_class_model(
    const Eigen::Matrix<double, 3, Eigen::Dynamic>& rgb,
    const Eigen::Matrix<double, 3, Eigen::Dynamic>& background_rgb, ColorSpace space,
    const gmm::EmConfig& em, int bg_components, double recall);

// Columns of rgb converted to `space`.
[[nodiscard]] Eigen::Matrix<double, 3, Eigen::Dynamic> convert_samples(
    const Eigen::Matrix<double, 3, Eigen::Dynamic>& rgb, ColorSpace space);

// Quantile q in [0, 1] of the model log-likelihoods of the columns of rgb (nearest rank).
[[nodiscard]] double log_likelihood_quantile(const ColorModel& model,
                                             const Eigen::Matrix<double, 3, Eigen::Dynamic>& rgb,
                                             double q);

}  // namespace sextant::ball_detector
