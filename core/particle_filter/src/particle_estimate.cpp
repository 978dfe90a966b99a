// The filter's point estimate: weighted mean and covariance of the dominant cluster of the
// cloud (mode_finder.hpp), the two heaviest clusters, and whether the set is concentrated.
#include <cmath>

#include "sextant/particle_filter/particle_filter.hpp"

namespace sextant::particle_filter {

void ParticleFilter::compute_estimate() noexcept {
  const auto n = static_cast<std::size_t>(n_);
  const ModeSummary m =
      modes_.find({x_.data(), n}, {y_.data(), n}, {theta_.data(), n}, {w_.data(), n}, config_.mode);
  Estimate e;
  e.clusters = m.clusters;
  e.modes = m.modes;
  e.top_modes = m.top;
  if (m.best_label < 0 || !(m.top[0].weight > 0.0)) {
    estimate_ = e;
    return;
  }
  e.pose = m.top[0].pose;
  double sw = 0.0;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    if (modes_.label_of(i) != m.best_label) continue;
    const Eigen::Vector3d d(x_[i] - e.pose.x, y_[i] - e.pose.y,
                            wrap_angle(theta_[i] - e.pose.theta));
    cov += w_[i] * d * d.transpose();
    sw += w_[i];
  }
  e.covariance = cov / sw;
  mean_pose_ = e.pose;
  e.cluster_weight = m.top[0].weight;
  e.concentrated =
      e.cluster_weight >= config_.localized_min_cluster_weight &&
      std::sqrt(e.covariance(0, 0) + e.covariance(1, 1)) <= config_.localized_max_std_xy &&
      std::sqrt(e.covariance(2, 2)) <= config_.localized_max_std_theta;
  // Without a scan the fit is not known: localized only if that check is off (decide_localized
  // sets it after each measurement update).
  e.localized = e.concentrated &&
                m.top[1].weight <= config_.localized_max_second_mode_ratio * m.top[0].weight &&
                !(config_.localized_min_inlier_fraction > 0.0);
  estimate_ = e;
}

}  // namespace sextant::particle_filter
