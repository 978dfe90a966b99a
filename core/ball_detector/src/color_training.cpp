#include "sextant/ball_detector/color_training.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace sextant::ball_detector {

Eigen::Matrix<double, 3, Eigen::Dynamic> convert_samples(
    const Eigen::Matrix<double, 3, Eigen::Dynamic>& rgb, ColorSpace space) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> out(3, rgb.cols());
  for (Eigen::Index i = 0; i < rgb.cols(); ++i)
    out.col(i) = convert_rgb(space, rgb(0, i), rgb(1, i), rgb(2, i));
  return out;
}

double log_likelihood_quantile(const ColorModel& model,
                               const Eigen::Matrix<double, 3, Eigen::Dynamic>& rgb, double q) {
  if (rgb.cols() == 0) return -INFINITY;
  std::vector<double> ll(static_cast<std::size_t>(rgb.cols()));
  for (Eigen::Index i = 0; i < rgb.cols(); ++i)
    ll[i] = model.log_likelihood_rgb(rgb(0, i), rgb(1, i), rgb(2, i));
  const auto k =
      static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(ll.size() - 1));
  std::nth_element(ll.begin(), ll.begin() + static_cast<std::ptrdiff_t>(k), ll.end());
  return ll[k];
}

ColorTraining train_color_model(const Eigen::Matrix<double, 3, Eigen::Dynamic>& rgb,
                                ColorSpace space, const gmm::EmConfig& em, double recall) {
  ColorTraining t;
  t.model.space = space;
  gmm::EmTrainer<3> trainer(em);
  const Eigen::Matrix<double, 3, Eigen::Dynamic> x = convert_samples(rgb, space);
  t.fit = trainer.fit(x);
  if (!t.fit.ok()) return t;
  t.model.mixture = t.fit.model;
  t.model.threshold = log_likelihood_quantile(t.model, rgb, 1.0 - recall);
  return t;
}

TwoClassTraining train_two_class_model(
    const Eigen::Matrix<double, 3, Eigen::Dynamic>& rgb,
    const Eigen::Matrix<double, 3, Eigen::Dynamic>& background_rgb, ColorSpace space,
    const gmm::EmConfig& em, int bg_components, double recall) {
  TwoClassTraining t;
  const ColorTraining ball = train_color_model(rgb, space, em, recall);
  t.fit = ball.fit;
  t.model = ball.model;
  if (!t.fit.ok()) return t;
  gmm::EmConfig bg = em;
  bg.max_samples =
      std::max<std::size_t>(em.max_samples, static_cast<std::size_t>(background_rgb.cols()));
  bg.components = bg_components;
  bg.max_components = std::max(bg.max_components, bg_components);
  gmm::EmTrainer<3> trainer(bg);
  t.background_fit = trainer.fit(convert_samples(background_rgb, space));
  if (!t.background_fit.ok()) return t;
  t.model.has_background = true;
  t.model.background = t.background_fit.model;
  t.model.threshold = log_likelihood_quantile(t.model, rgb, 1.0 - recall);
  return t;
}

}  // namespace sextant::ball_detector
