// The filter's point estimate: weighted mean and covariance of the dominant cluster.
// Clusters are 8-connected components of occupied (x, y) bins of size cluster_bin_xy; the one
// with the largest total weight wins. Heading uses the circular mean atan2(sum w sin, sum w cos).
#include <cmath>

#include "sextant/particle_filter/particle_filter.hpp"

namespace sextant::particle_filter {

void ParticleFilter::compute_estimate() noexcept {
  const auto n = static_cast<std::size_t>(n_);
  bins_.clear();
  const double inv = 1.0 / config_.cluster_bin_xy;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t b = bins_.insert(BinTable::pack(bin_index(x_[i] * inv), bin_index(y_[i] * inv), 0));
    bin_of_particle_[i] = b;  // never -1: at most n distinct bins, capacity is max_particles
  }
  const std::size_t nb = bins_.size();
  for (std::size_t b = 0; b < nb; ++b) {
    bin_weight_[b] = 0.0;
    bin_label_[b] = -1;
  }
  for (std::size_t i = 0; i < n; ++i) bin_weight_[static_cast<std::size_t>(bin_of_particle_[i])] += w_[i];
  // Label components by breadth-first search over the 8 neighbours.
  int labels = 0, best_label = -1;
  double best_weight = -1.0;
  for (std::size_t start = 0; start < nb; ++start) {
    if (bin_label_[start] >= 0) continue;
    const int label = labels++;
    double weight = 0.0;
    std::size_t head = 0, tail = 0;
    bfs_queue_[tail++] = static_cast<std::int32_t>(start);
    bin_label_[start] = label;
    while (head < tail) {
      const auto b = static_cast<std::size_t>(bfs_queue_[head++]);
      weight += bin_weight_[b];
      const std::uint64_t key = bins_.key(b);
      constexpr std::int64_t kOffset = 1 << 20;
      const auto bx = static_cast<std::int64_t>((key >> 42) & ((1u << 21) - 1)) - kOffset;
      const auto by = static_cast<std::int64_t>((key >> 21) & ((1u << 21) - 1)) - kOffset;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0) continue;
          const std::int32_t nbi = bins_.find(BinTable::pack(bx + dx, by + dy, 0));
          if (nbi >= 0 && bin_label_[static_cast<std::size_t>(nbi)] < 0) {
            bin_label_[static_cast<std::size_t>(nbi)] = label;
            bfs_queue_[tail++] = nbi;
          }
        }
      }
    }
    if (weight > best_weight) {
      best_weight = weight;
      best_label = label;
    }
  }
  double sw = 0.0, sx = 0.0, sy = 0.0, ss = 0.0, sc = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (bin_label_[static_cast<std::size_t>(bin_of_particle_[i])] != best_label) continue;
    sw += w_[i];
    sx += w_[i] * x_[i];
    sy += w_[i] * y_[i];
    ss += w_[i] * std::sin(theta_[i]);
    sc += w_[i] * std::cos(theta_[i]);
  }
  Estimate e;
  e.clusters = labels;
  if (sw <= 0.0) {
    estimate_ = e;
    return;
  }
  e.pose = {sx / sw, sy / sw, std::atan2(ss, sc)};
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    if (bin_label_[static_cast<std::size_t>(bin_of_particle_[i])] != best_label) continue;
    const Eigen::Vector3d d(x_[i] - e.pose.x, y_[i] - e.pose.y, wrap_angle(theta_[i] - e.pose.theta));
    cov += (w_[i] / sw) * d * d.transpose();
  }
  e.covariance = cov;
  mean_pose_ = e.pose;
  e.cluster_weight = sw;  // weights are normalised to sum 1
  e.localized = e.cluster_weight >= config_.localized_min_cluster_weight &&
                std::sqrt(cov(0, 0) + cov(1, 1)) <= config_.localized_max_std_xy &&
                std::sqrt(cov(2, 2)) <= config_.localized_max_std_theta;
  estimate_ = e;
}

}  // namespace sextant::particle_filter
