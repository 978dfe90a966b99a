#include "sextant/localizer/message_conversion.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <span>

namespace sextant::localizer {

particle_filter::ScanView scan_view(const sextant::laser_scan_t& s) noexcept {
  particle_filter::ScanView v;
  v.utime = s.utime;
  v.angle_min = s.angle_min;
  v.angle_increment = s.angle_increment;
  v.range_min = s.range_min;
  v.range_max = s.range_max;
  v.ranges = std::span<const float>(s.ranges.data(), s.ranges.size());
  return v;
}

const char* scan_geometry_problem(const sextant::laser_scan_t& s) noexcept {
  constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
  if (!std::isfinite(s.angle_min) || !std::isfinite(s.angle_increment))
    return "angle_min/angle_increment not finite";
  if (s.nranges > 1 && s.angle_increment == 0.0f) return "angle_increment is 0";
  if (std::abs(static_cast<double>(s.angle_min)) > kTwoPi) return "|angle_min| > 2 pi";
  const double fov = std::abs(static_cast<double>(s.angle_increment)) * std::max(0, s.nranges - 1);
  if (fov > kTwoPi + 1e-3) return "field of view |angle_increment| (n - 1) > 2 pi";
  if (!std::isfinite(s.range_min) || s.range_min < 0.0f) return "range_min not finite or < 0";
  if (std::isnan(s.range_max) || !(s.range_max > s.range_min))
    return "range_max NaN or <= range_min";
  return nullptr;
}

particle_filter::Pose2 map_to_odom(const particle_filter::Pose2& map_pose,
                                   const particle_filter::Pose2& odometry_pose) noexcept {
  return particle_filter::compose(
      map_pose, particle_filter::between(odometry_pose, particle_filter::Pose2{}));
}

void fill_pose(std::int64_t utime, const particle_filter::Pose2& pose, const Eigen::Matrix3d& cov,
               sextant::pose2d_t& out) noexcept {
  out.utime = utime;
  out.x = pose.x;
  out.y = pose.y;
  out.theta = pose.theta;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.cov[3 * r + c] = cov(r, c);
}

void reserve_particle_set(int max_published, sextant::particle_set_t& out) {
  const auto m = static_cast<std::size_t>(max_published);
  out.x.reserve(m);
  out.y.reserve(m);
  out.theta.reserve(m);
  out.weight.reserve(m);
}

void fill_particle_set(std::int64_t utime, const particle_filter::ParticleFilter& f,
                       int max_published, sextant::particle_set_t& out) noexcept {
  const int n = f.particle_count();
  const int m = n < max_published ? n : max_published;
  out.utime = utime;
  out.total_particles = n;
  out.nparticles = m;
  const auto sm = static_cast<std::size_t>(m);
  out.x.resize(sm);  // within the reserved capacity: no allocation
  out.y.resize(sm);
  out.theta.resize(sm);
  out.weight.resize(sm);
  const auto x = f.x(), y = f.y(), th = f.theta(), w = f.weights();
  double sum = 0.0;
  for (int i = 0; i < m; ++i) {
    // Evenly spaced indices: a deterministic, unbiased thinning of an unordered set.
    const auto k = static_cast<std::size_t>((static_cast<double>(i) + 0.5) * n / m);
    out.x[static_cast<std::size_t>(i)] = static_cast<float>(x[k]);
    out.y[static_cast<std::size_t>(i)] = static_cast<float>(y[k]);
    out.theta[static_cast<std::size_t>(i)] = static_cast<float>(th[k]);
    const double wk = w[k];
    sum += wk;
    out.weight[static_cast<std::size_t>(i)] = static_cast<float>(wk);
  }
  for (int i = 0; i < m; ++i) {
    float& wi = out.weight[static_cast<std::size_t>(i)];
    wi = sum > 0.0 ? static_cast<float>(static_cast<double>(wi) / sum)
                   : 1.0f / static_cast<float>(m);
  }
  const particle_filter::Estimate& e = f.estimate();
  out.localized = e.localized ? 1 : 0;
  out.modes = e.modes;
  for (std::size_t k = 0; k < 2; ++k) {
    out.mode_weight[k] = e.top_modes[k].weight;
    out.mode_x[k] = e.top_modes[k].pose.x;
    out.mode_y[k] = e.top_modes[k].pose.y;
    out.mode_theta[k] = e.top_modes[k].pose.theta;
  }
}

bool initial_pose(const sextant::pose2d_t& msg, const Eigen::Matrix3d& default_cov,
                  particle_filter::Pose2& pose, Eigen::Matrix3d& cov) noexcept {
  pose = {msg.x, msg.y, particle_filter::wrap_angle(msg.theta)};
  if (!pose.finite()) return false;
  bool all_zero = true;
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(msg.cov[i])) return false;
    all_zero = all_zero && msg.cov[i] == 0.0;
  }
  if (all_zero) {  // pose2d_t: all zero = unknown
    cov = default_cov;
    return true;
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) cov(r, c) = msg.cov[3 * r + c];
  if (!cov.isApprox(cov.transpose(), 1e-9)) return false;
  const Eigen::LLT<Eigen::Matrix3d> llt(cov);  // positive definite <=> Cholesky succeeds
  return llt.info() == Eigen::Success;
}

}  // namespace sextant::localizer
