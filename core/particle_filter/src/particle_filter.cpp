#include "sextant/particle_filter/particle_filter.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "sextant/particle_filter/systematic_resampling.hpp"

namespace sextant::particle_filter {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

std::string ParticleFilterConfig::validate() const {
  if (max_particles < 1 || max_particles > 10'000'000) return "max_particles: must be in [1, 1e7]";
  if (min_particles < 1 || min_particles > max_particles)
    return "min_particles: must be in [1, max_particles]";
  for (double a : {motion.alpha1, motion.alpha2, motion.alpha3, motion.alpha4}) {
    if (!(a >= 0.0) || !std::isfinite(a)) return "motion.alpha1..alpha4: must be finite and >= 0";
  }
  if (std::string e = measurement.validate(); !e.empty()) return e;
  if (max_beams < 1) return "max_beams: must be >= 1";
  if (max_scan_ranges < 1) return "max_scan_ranges: must be >= 1";
  if (!laser_pose.finite()) return "laser_pose: must be finite";
  if (!(resample_ess_fraction >= 0.0 && resample_ess_fraction <= 1.0))
    return "resample_ess_fraction: must be in [0, 1]";
  if (!(alpha_slow >= 0.0 && alpha_slow <= 1.0)) return "alpha_slow: must be in [0, 1]";
  if (!(alpha_fast >= 0.0 && alpha_fast <= 1.0)) return "alpha_fast: must be in [0, 1]";
  if (alpha_slow > 0.0 && !(alpha_fast > alpha_slow)) return "alpha_fast: must exceed alpha_slow";
  if (!(recovery_ratio > 0.0 && recovery_ratio <= 1.0)) return "recovery_ratio: must be in (0, 1]";
  if (!(inlier_distance > 0.0) || !std::isfinite(inlier_distance))
    return "inlier_distance: must be > 0";
  if (!(kld_epsilon > 0.0 && kld_epsilon < 1.0)) return "kld_epsilon: must be in (0, 1)";
  if (!(kld_z > 0.0 && std::isfinite(kld_z))) return "kld_z: must be > 0";
  if (!(kld_bin_xy > 0.0) || !(kld_bin_theta > 0.0)) return "kld_bin_xy/kld_bin_theta: must be > 0";
  if (std::string e = mode.validate(); !e.empty()) return e;
  if (!(update_min_d >= 0.0) || !(update_min_a >= 0.0))
    return "update_min_d/update_min_a: must be >= 0";
  if (!(update_max_interval >= 0.0) || !std::isfinite(update_max_interval)) {
    return "update_max_interval: must be finite and >= 0";
  }
  if (!(motion.min_rotation_std >= 0.0) || !std::isfinite(motion.min_rotation_std) ||
      !(motion.min_translation_std >= 0.0) || !std::isfinite(motion.min_translation_std)) {
    return "motion.min_rotation_std/min_translation_std: must be finite and >= 0";
  }
  if (odometry_buffer < 2) return "odometry_buffer: must be >= 2";
  if (max_odometry_hold_us < 0) return "max_odometry_hold_us: must be >= 0";
  if (!(localized_min_cluster_weight >= 0.0 && localized_min_cluster_weight <= 1.0)) {
    return "localized_min_cluster_weight: must be in [0, 1]";
  }
  if (!(localized_max_std_xy > 0.0) || !(localized_max_std_theta > 0.0)) {
    return "localized_max_std_xy/localized_max_std_theta: must be > 0";
  }
  if (!(localized_max_second_mode_ratio >= 0.0 && localized_max_second_mode_ratio <= 1.0)) {
    return "localized_max_second_mode_ratio: must be in [0, 1]";
  }
  if (!(localized_min_inlier_fraction >= 0.0 && localized_min_inlier_fraction <= 1.0)) {
    return "localized_min_inlier_fraction: must be in [0, 1]";
  }
  if (global_candidates_per_particle < 1 || global_candidates_per_particle > 1000) {
    return "global_candidates_per_particle: must be in [1, 1000]";
  }
  if (!(uniform_min_obstacle_distance >= 0.0) || !std::isfinite(uniform_min_obstacle_distance)) {
    return "uniform_min_obstacle_distance: must be finite and >= 0";
  }
  if (!(sensor_reset_ratio >= 0.0 && sensor_reset_ratio < 1.0))
    return "sensor_reset_ratio: must be in [0, 1)";
  if (!(beam_skip_distance >= 0.0) || !std::isfinite(beam_skip_distance)) {
    return "beam_skip_distance: must be finite and >= 0";
  }
  if (!(beam_skip_threshold >= 0.0 && beam_skip_threshold <= 1.0))
    return "beam_skip_threshold: must be in [0, 1]";
  if (!(beam_skip_error_threshold >= 0.0 && beam_skip_error_threshold <= 1.0)) {
    return "beam_skip_error_threshold: must be in [0, 1]";
  }
  if (beam_skip_samples < 1) return "beam_skip_samples: must be >= 1";
  if (!(unlocalized_likelihood_exponent > 0.0 && unlocalized_likelihood_exponent <= 1.0)) {
    return "unlocalized_likelihood_exponent: must be in (0, 1]";
  }
  if (refine_beams < 0) return "refine_beams: must be >= 0";
  if (!(refine_step_xy > 0.0) || !std::isfinite(refine_step_xy) || !(refine_step_theta > 0.0) ||
      !std::isfinite(refine_step_theta)) {
    return "refine_step_xy/refine_step_theta: must be finite and > 0";
  }
  if (!(refine_max_shift_xy >= 0.0) || !std::isfinite(refine_max_shift_xy) ||
      !(refine_max_shift_theta >= 0.0) || !std::isfinite(refine_max_shift_theta)) {
    return "refine_max_shift_xy/refine_max_shift_theta: must be finite and >= 0";
  }
  if (!(refine_prior_min_std_xy > 0.0) || !std::isfinite(refine_prior_min_std_xy) ||
      !(refine_prior_min_std_theta > 0.0) || !std::isfinite(refine_prior_min_std_theta)) {
    return "refine_prior_min_std_xy/refine_prior_min_std_theta: must be finite and > 0";
  }
  return "";
}

namespace {
const ParticleFilterConfig& checked(const ParticleFilterConfig& c) {
  if (std::string e = c.validate(); !e.empty()) throw std::invalid_argument(e);
  return c;
}
}  // namespace

ParticleFilter::ParticleFilter(const ParticleFilterConfig& config, const GridView& map)
    : config_(checked(config)),
      model_(config.measurement, map, static_cast<std::size_t>(config.max_scan_ranges)),
      rng_(config.seed),
      bins_(static_cast<std::size_t>(config.max_particles)),
      modes_(static_cast<std::size_t>(config.max_particles)),
      odometry_(config.odometry_buffer) {
  if (model_.free_cells().empty()) throw std::invalid_argument("map: has no free cell");
  const auto cap = static_cast<std::size_t>(config.max_particles);
  for (auto* v : {&x_, &y_, &theta_, &log_w_, &w_, &nx_, &ny_, &ntheta_, &log_l_})
    v->assign(cap, 0.0);
  indices_.assign(cap, 0);
  beams_.resize(static_cast<std::size_t>(config.max_scan_ranges));
  refine_beams_.resize(
      static_cast<std::size_t>(config.max_scan_ranges));  // also the localized check's
  if (config.refine_beams > 0) {
    for (auto* v : {&rx_, &ry_, &rtheta_, &rl_}) v->assign(27, 0.0);
  }
  for (const std::int32_t cell : model_.free_cells()) {
    if (model_.distance_at(cell % model_.width(), cell / model_.width()) >=
        config.uniform_min_obstacle_distance) {
      uniform_cells_.push_back(cell);
    }
  }
  if (uniform_cells_.empty())
    uniform_cells_.assign(model_.free_cells().begin(), model_.free_cells().end());
  if (config.global_candidates_per_particle > 1) {
    for (auto* v : {&cx_, &cy_, &ctheta_, &cl_}) v->assign(cap, 0.0);
    merge_.assign(2 * cap, 0.0);
  }
}

void ParticleFilter::init_gaussian(const Pose2& mean, const Eigen::Matrix3d& covariance) noexcept {
  // Sample x = mean + L n with L the Cholesky factor (LDLT-free: a 3x3 LLT on the stack).
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  Eigen::LLT<Eigen::Matrix3d> llt(covariance);
  if (llt.info() == Eigen::Success && covariance.allFinite()) l = llt.matrixL();
  n_ = config_.max_particles;
  for (int i = 0; i < n_; ++i) {
    const Eigen::Vector3d z(normal_(rng_), normal_(rng_), normal_(rng_));
    const Eigen::Vector3d d = l * z;
    x_[static_cast<std::size_t>(i)] = mean.x + d(0);
    y_[static_cast<std::size_t>(i)] = mean.y + d(1);
    theta_[static_cast<std::size_t>(i)] = wrap_angle(mean.theta + d(2));
    log_w_[static_cast<std::size_t>(i)] = 0.0;
  }
  pending_global_search_ = false;
  initialized_ = true;
  force_update_ = true;
  w_slow_ = w_fast_ = 0.0;
  normalise_weights();
  compute_estimate();
}

Pose2 ParticleFilter::random_free_pose() noexcept {
  const std::span<const std::int32_t> free = uniform_cells_;
  const auto k = static_cast<std::size_t>(uniform_(rng_) * static_cast<double>(free.size()));
  const std::int32_t cell = free[std::min(k, free.size() - 1)];
  const int col = cell % model_.width(), row = cell / model_.width();
  const double res = model_.resolution();
  return {model_.origin_x() + (col + uniform_(rng_)) * res,
          model_.origin_y() + (row + uniform_(rng_)) * res,
          wrap_angle((2.0 * uniform_(rng_) - 1.0) * kPi)};
}

void ParticleFilter::init_global() noexcept {
  n_ = config_.max_particles;
  for (int i = 0; i < n_; ++i) {
    const Pose2 p = random_free_pose();
    x_[static_cast<std::size_t>(i)] = p.x;
    y_[static_cast<std::size_t>(i)] = p.y;
    theta_[static_cast<std::size_t>(i)] = p.theta;
    log_w_[static_cast<std::size_t>(i)] = 0.0;
  }
  initialized_ = true;
  force_update_ = true;
  w_slow_ = w_fast_ = 0.0;
  pending_global_search_ = config_.global_candidates_per_particle > 1;
  normalise_weights();
  compute_estimate();
}

void ParticleFilter::global_candidate_search(int beams) noexcept {
  // Keeps the N best of K*N uniform candidates: the kept set (x_, log_l_) and one chunk (cx_,
  // cl_) are merged by the N-th largest log-likelihood of their union (nth_element on a copy).
  ++stats_.global_candidate_searches;
  const auto n = static_cast<std::size_t>(config_.max_particles);
  n_ = config_.max_particles;
  const std::span<const BeamEndpoint> b(beams_.data(), static_cast<std::size_t>(beams));
  const auto lx = static_cast<float>(config_.laser_pose.x),
             ly = static_cast<float>(config_.laser_pose.y);
  for (int chunk = 0; chunk < config_.global_candidates_per_particle; ++chunk) {
    std::vector<double>& tx = chunk == 0 ? x_ : cx_;
    std::vector<double>& ty = chunk == 0 ? y_ : cy_;
    std::vector<double>& tt = chunk == 0 ? theta_ : ctheta_;
    std::vector<double>& tl = chunk == 0 ? log_l_ : cl_;
    for (std::size_t i = 0; i < n; ++i) {
      const Pose2 p = random_free_pose();
      tx[i] = p.x;
      ty[i] = p.y;
      tt[i] = p.theta;
    }
    model_.log_likelihood({tx.data(), n}, {ty.data(), n}, {tt.data(), n}, b, lx, ly,
                          {tl.data(), n});
    if (chunk == 0) continue;
    std::copy(log_l_.begin(), log_l_.begin() + static_cast<std::ptrdiff_t>(n), merge_.begin());
    std::copy(cl_.begin(), cl_.begin() + static_cast<std::ptrdiff_t>(n),
              merge_.begin() + static_cast<std::ptrdiff_t>(n));
    // merge_[n - 1] after partitioning descending = the N-th largest value of the union.
    std::nth_element(merge_.begin(), merge_.begin() + static_cast<std::ptrdiff_t>(n - 1),
                     merge_.begin() + static_cast<std::ptrdiff_t>(2 * n), std::greater<>());
    const double threshold = merge_[n - 1];
    // Candidates strictly above the threshold replace kept particles strictly below it (both
    // counts are equal up to ties at the threshold, which are kept as they are).
    std::size_t j = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!(log_l_[i] < threshold)) continue;
      while (j < n && !(cl_[j] > threshold)) ++j;
      if (j == n) break;
      x_[i] = cx_[j];
      y_[i] = cy_[j];
      theta_[i] = ctheta_[j];
      log_l_[i] = cl_[j];
      ++j;
    }
  }
  for (std::size_t i = 0; i < n; ++i) log_w_[i] = 0.0;
  normalise_weights();
}

void ParticleFilter::add_odometry(std::int64_t utime, const Pose2& odom) noexcept {
  ++stats_.odometry_received;
  if (!odom.finite()) {
    ++stats_.odometry_nonfinite;
    return;
  }
  if (!odometry_.empty() && utime <= odometry_.newest_utime()) {
    ++stats_.odometry_time_backwards;
    return;
  }
  odometry_.push(utime, odom);
}

void ParticleFilter::update_recovery_averages(double w_avg) noexcept {
  if (!std::isfinite(w_avg)) return;
  w_slow_ = w_slow_ == 0.0 ? w_avg : w_slow_ + config_.alpha_slow * (w_avg - w_slow_);
  w_fast_ = w_fast_ == 0.0 ? w_avg : w_fast_ + config_.alpha_fast * (w_avg - w_fast_);
}

double ParticleFilter::inlier_fraction(const Pose2& pose,
                                       std::span<const BeamEndpoint> beams) const noexcept {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double inv = 1.0 / model_.resolution();
  int inliers = 0;
  for (const BeamEndpoint& e : beams) {
    const double x = pose.x + c * e.x - s * e.y, y = pose.y + s * e.x + c * e.y;
    const int col = static_cast<int>(std::floor((x - model_.origin_x()) * inv));
    const int row = static_cast<int>(std::floor((y - model_.origin_y()) * inv));
    if (col >= 0 && row >= 0 && col < model_.width() && row < model_.height() &&
        model_.distance_at(col, row) <= config_.inlier_distance) {
      ++inliers;
    }
  }
  return beams.empty() ? 0.0 : static_cast<double>(inliers) / static_cast<double>(beams.size());
}

void ParticleFilter::decide_localized(const ScanView& scan, const Pose2& rel) noexcept {
  Estimate& e = estimate_;
  const double second = e.top_modes[1].weight;
  const bool dominant = second <= config_.localized_max_second_mode_ratio * e.top_modes[0].weight;
  e.inlier_fraction = 0.0;
  if (e.concentrated && !pending_global_search_) {
    const int take = config_.refine_beams > 0 ? config_.refine_beams : config_.max_beams;
    const int nb = select_beams(scan, take, refine_beams_.data());
    // estimate_.pose is stored relative to the odometry of the last update (see refine_estimate).
    e.inlier_fraction =
        inlier_fraction(compose(e.pose, rel), {refine_beams_.data(), static_cast<std::size_t>(nb)});
  }
  e.localized = e.concentrated && dominant && !pending_global_search_ &&
                e.inlier_fraction >= config_.localized_min_inlier_fraction;
}

Pose2 ParticleFilter::pose_at(std::int64_t utime) const noexcept {
  if (!has_reference_odom_) return estimate_.pose;
  const std::optional<Pose2> odom = odometry_.at(utime, config_.max_odometry_hold_us);
  if (!odom) return estimate_.pose;
  return compose(estimate_.pose, between(reference_odom_, *odom));
}

void ParticleFilter::reset_odometry() noexcept {
  odometry_.clear();
  has_reference_odom_ = false;
}

bool ParticleFilter::beam_is_valid(const ScanView& scan, float r) const noexcept {
  return std::isfinite(r) && r >= scan.range_min && r < scan.range_max &&
         r < static_cast<float>(config_.measurement.z_range);
}

int ParticleFilter::select_beams(const ScanView& scan, int take_max, BeamEndpoint* out_beams,
                                 int* valid_beams) const noexcept {
  // Evenly spaced subsample of the valid beams: first count them, then take every stride-th.
  const std::size_t n = scan.ranges.size();
  int valid = 0;
  for (std::size_t i = 0; i < n; ++i) valid += beam_is_valid(scan, scan.ranges[i]) ? 1 : 0;
  if (valid_beams != nullptr) *valid_beams = valid;
  if (valid == 0 || !std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment))
    return 0;
  const int take = std::min(valid, take_max);
  const double stride = static_cast<double>(valid) / take;
  const double lc = std::cos(config_.laser_pose.theta), ls = std::sin(config_.laser_pose.theta);
  int seen = 0, out = 0;
  double next = 0.0;
  for (std::size_t i = 0; i < n && out < take; ++i) {
    const float r = scan.ranges[i];
    if (!beam_is_valid(scan, r)) continue;
    if (seen >= static_cast<int>(next)) {
      const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
      const double bx = r * std::cos(a), by = r * std::sin(a);
      out_beams[out] = {static_cast<float>(config_.laser_pose.x + lc * bx - ls * by),
                        static_cast<float>(config_.laser_pose.y + ls * bx + lc * by)};
      ++out;
      next += stride;
    }
    ++seen;
  }
  return out;
}

int ParticleFilter::prepare_beams(const ScanView& scan) noexcept {
  int valid = 0;
  const int nb = select_beams(scan, config_.max_beams, beams_.data(), &valid);
  stats_.beams_invalid += scan.ranges.size() - static_cast<std::size_t>(valid);
  return nb;
}

void ParticleFilter::refine_estimate(const ScanView& scan, const Pose2& rel) noexcept {
  if (config_.refine_beams <= 0 || !estimate_.concentrated || pending_global_search_) return;
  const int nb = select_beams(scan, config_.refine_beams, refine_beams_.data());
  if (nb == 0) return;
  const std::span<const BeamEndpoint> b(refine_beams_.data(), static_cast<std::size_t>(nb));
  const auto lx = static_cast<float>(config_.laser_pose.x),
             ly = static_cast<float>(config_.laser_pose.y);
  const Pose2 mean = compose(mean_pose_, rel);
  Pose2 best = mean;
  // Prior: the cluster's covariance (floored: a collapsed cloud is not certain to the mm), so a
  // direction the scan does not constrain (a corridor's axis) stays at the filter's mean.
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();  // fixed size: no allocation
  bool use_prior = false;
  if (config_.refine_prior) {
    Eigen::Matrix3d cov = estimate_.covariance;
    cov(0, 0) += config_.refine_prior_min_std_xy * config_.refine_prior_min_std_xy;
    cov(1, 1) += config_.refine_prior_min_std_xy * config_.refine_prior_min_std_xy;
    cov(2, 2) += config_.refine_prior_min_std_theta * config_.refine_prior_min_std_theta;
    info = cov.inverse();
    use_prior = info.allFinite();
  }
  double step_xy = config_.refine_step_xy, step_th = config_.refine_step_theta;
  // Halving 4 times ends at 1/16 of the first steps (1.25 mm / 0.036 deg at the defaults),
  // well below what 5 cm cells resolve; the pass limit bounds the cost if the score keeps rising.
  int halvings = 0;
  for (int pass = 0; pass < 64 && halvings <= 4; ++pass) {
    std::size_t k = 0;
    for (int dt = -1; dt <= 1; ++dt) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx, ++k) {
          rx_[k] = best.x + dx * step_xy;
          ry_[k] = best.y + dy * step_xy;
          rtheta_[k] = best.theta + dt * step_th;
        }
      }
    }
    model_.log_likelihood(rx_, ry_, rtheta_, b, lx, ly, rl_);
    if (use_prior) {
      for (std::size_t i = 0; i < k; ++i) {
        const Eigen::Vector3d d(rx_[i] - mean.x, ry_[i] - mean.y,
                                wrap_angle(rtheta_[i] - mean.theta));
        rl_[i] -= 0.5 * d.dot(info * d);
      }
    }
    std::size_t arg = 13;  // the centre (dx = dy = dt = 0): ties keep the current pose
    for (std::size_t i = 0; i < k; ++i) {
      const bool inside =
          std::hypot(rx_[i] - mean.x, ry_[i] - mean.y) <= config_.refine_max_shift_xy &&
          std::abs(wrap_angle(rtheta_[i] - mean.theta)) <= config_.refine_max_shift_theta;
      if (inside && rl_[i] > rl_[arg]) arg = i;
    }
    if (arg == 13) {
      step_xy *= 0.5;
      step_th *= 0.5;
      ++halvings;
    } else {
      best = {rx_[arg], ry_[arg], wrap_angle(rtheta_[arg])};
    }
  }
  // Stored relative to the odometry of the last update, so pose_at(scan time) returns `best`.
  estimate_.pose = compose(best, between(rel, Pose2{}));
}

int ParticleFilter::skip_unexpected_beams(int nb) noexcept {
  // amcl's beam skipping, on an even subsample of the particles (the full set would double
  // the update cost; a few hundred particles estimate a fraction to a few percent).
  const int samples = std::min(n_, config_.beam_skip_samples);
  if (samples < 1 || nb < 1) return nb;
  const double inv = 1.0 / model_.resolution();
  const double stride = static_cast<double>(n_) / samples;
  const auto need = static_cast<int>(std::ceil(config_.beam_skip_threshold * samples));
  int kept = 0;
  for (int b = 0; b < nb; ++b) {
    const BeamEndpoint e = beams_[static_cast<std::size_t>(b)];
    int near = 0;
    for (int s = 0; s < samples && near < need; ++s) {
      const auto i = static_cast<std::size_t>(s * stride);
      const double c = std::cos(theta_[i]), sn = std::sin(theta_[i]);
      const double x = x_[i] + c * e.x - sn * e.y, y = y_[i] + sn * e.x + c * e.y;
      const int col = static_cast<int>(std::floor((x - model_.origin_x()) * inv));
      const int row = static_cast<int>(std::floor((y - model_.origin_y()) * inv));
      if (col >= 0 && row >= 0 && col < model_.width() && row < model_.height() &&
          model_.distance_at(col, row) <= config_.beam_skip_distance) {
        ++near;
      }
    }
    if (near >= need) beams_[static_cast<std::size_t>(kept++)] = e;  // kept <= b: in place
  }
  if (nb - kept > config_.beam_skip_error_threshold * nb) {
    // Too many would go: the set, not the world, is probably wrong. The skipped beams were
    // overwritten, so rebuild them from the scan: signalled to the caller by returning -1.
    return -1;
  }
  stats_.beams_skipped += static_cast<std::uint64_t>(nb - kept);
  return kept;
}

void ParticleFilter::motion_update(const OdometryDelta& delta) noexcept {
  const OdometryDeltaVariance var = odometry_delta_variance(delta, config_.motion);
  for (int i = 0; i < n_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const OdometryDelta s = sample_odometry_delta(delta, var, normal_, rng_);
    const Pose2 p = apply_odometry_delta({x_[k], y_[k], theta_[k]}, s);
    x_[k] = p.x;
    y_[k] = p.y;
    theta_[k] = p.theta;
  }
}

void ParticleFilter::normalise_weights() noexcept {
  const auto n = static_cast<std::size_t>(n_);
  double max_log = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) max_log = std::max(max_log, log_w_[i]);
  if (!std::isfinite(max_log)) max_log = 0.0;
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    log_w_[i] -= max_log;  // keep log weights bounded: the largest is 0
    w_[i] = std::exp(log_w_[i]);
    sum += w_[i];
  }
  for (std::size_t i = 0; i < n; ++i) {
    w_[i] /= sum;
    sum2 += w_[i] * w_[i];
  }
  ess_ = sum2 > 0.0 ? 1.0 / sum2 : 0.0;  // (sum w)^2 / sum w^2 with sum w = 1
}

int ParticleFilter::kld_particle_count(std::size_t k) const noexcept {
  if (!config_.kld_sampling) return config_.max_particles;
  if (k <= 1) return config_.min_particles;
  const double km1 = static_cast<double>(k - 1);
  const double a = 2.0 / (9.0 * km1);
  const double b = 1.0 - a + std::sqrt(a) * config_.kld_z;
  const double n = km1 / (2.0 * config_.kld_epsilon) * b * b * b;
  if (!(n < static_cast<double>(config_.max_particles))) return config_.max_particles;
  return std::clamp(static_cast<int>(std::ceil(n)), config_.min_particles, config_.max_particles);
}

void ParticleFilter::resample() noexcept {
  // KLD: bins occupied by the current (moved, weighted) set decide the size of the new set.
  bins_.clear();
  const double inv_xy = 1.0 / config_.kld_bin_xy, inv_th = 1.0 / config_.kld_bin_theta;
  for (int i = 0; i < n_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    (void)bins_.insert(BinTable::pack(bin_index(x_[k] * inv_xy), bin_index(y_[k] * inv_xy),
                                      bin_index(theta_[k] * inv_th)));
  }
  const int m = kld_particle_count(bins_.size());
  const std::span<std::size_t> idx(indices_.data(), static_cast<std::size_t>(m));
  if (!systematic_resample({w_.data(), static_cast<std::size_t>(n_)}, uniform_(rng_), idx)) return;
  // Augmented MCL injection probability (table 8.3 line 14, scaled by recovery_ratio).
  const double p_inject = (config_.alpha_slow > 0.0 && w_slow_ > 0.0)
                              ? std::max(0.0, 1.0 - w_fast_ / (config_.recovery_ratio * w_slow_))
                              : 0.0;
  std::uint64_t injected = 0;
  for (std::size_t j = 0; j < idx.size(); ++j) {
    if (p_inject > 0.0 && uniform_(rng_) < p_inject) {
      const Pose2 p = random_free_pose();
      nx_[j] = p.x;
      ny_[j] = p.y;
      ntheta_[j] = p.theta;
      ++injected;
    } else {
      nx_[j] = x_[idx[j]];
      ny_[j] = y_[idx[j]];
      ntheta_[j] = theta_[idx[j]];
    }
  }
  stats_.injected_particles += injected;
  n_ = m;
  std::swap(x_, nx_);
  std::swap(y_, ny_);
  std::swap(theta_, ntheta_);
  std::fill(log_w_.begin(), log_w_.begin() + n_, 0.0);
  ++stats_.resamples;
}

UpdateResult ParticleFilter::update(const ScanView& scan) noexcept {
  ++stats_.scans_received;
  if (!initialized_) {
    ++stats_.scans_not_initialized;
    return UpdateResult::kRejected;
  }
  if (any_scan_ && scan.utime < last_scan_utime_) {
    ++stats_.scans_time_backwards;
    return UpdateResult::kRejected;
  }
  if (scan.ranges.size() > static_cast<std::size_t>(config_.max_scan_ranges)) {
    ++stats_.scans_too_large;
    return UpdateResult::kRejected;
  }
  const std::optional<Pose2> odom = odometry_.at(scan.utime, config_.max_odometry_hold_us);
  if (!odom) {
    ++stats_.scans_without_odometry;
    return UpdateResult::kRejected;
  }
  any_scan_ = true;
  last_scan_utime_ = scan.utime;
  if (!has_reference_odom_) {
    reference_odom_ = *odom;
    has_reference_odom_ = true;
  }
  const OdometryDelta delta = decompose_odometry(reference_odom_, *odom);
  const Pose2 rel = between(reference_odom_, *odom);
  const bool stale =
      config_.update_max_interval > 0.0 &&
      static_cast<double>(scan.utime - last_update_utime_) >= 1e6 * config_.update_max_interval;
  if (!force_update_ && !stale && std::hypot(rel.x, rel.y) < config_.update_min_d &&
      std::abs(rel.theta) < config_.update_min_a) {
    ++stats_.no_motion_skips;
    // A turn the odometry missed shows in the scan before the next update: the published pose
    // follows it (FR-079: the reference turns 6-10 deg in one scan with < 2 deg of odometry).
    refine_estimate(scan, rel);
    return UpdateResult::kNoMotion;
  }
  force_update_ = false;
  reference_odom_ = *odom;
  last_update_utime_ = scan.utime;
  motion_update(delta);
  int nb = prepare_beams(scan);
  if (nb > 0 && config_.beam_skip_distance > 0.0 && estimate_.concentrated &&
      !pending_global_search_) {
    const int kept = skip_unexpected_beams(nb);
    if (kept >= 0) {
      nb = kept;
    } else {  // keep every beam: rebuild them (the invalid ones are already counted)
      const std::uint64_t invalid = stats_.beams_invalid;
      nb = prepare_beams(scan);
      stats_.beams_invalid = invalid;
    }
  }
  if (nb == 0) {
    ++stats_.scans_no_valid_beams;
    compute_estimate();
    return UpdateResult::kMotionOnly;
  }
  if (pending_global_search_ ||
      (config_.sensor_reset_ratio > 0.0 && config_.alpha_slow > 0.0 && w_slow_ > 0.0 &&
       w_fast_ < config_.sensor_reset_ratio * w_slow_ && !cl_.empty())) {
    pending_global_search_ = false;
    global_candidate_search(nb);
    w_slow_ = w_fast_ = 0.0;  // the averages restart from the new set
  } else {
    const auto n = static_cast<std::size_t>(n_);
    model_.log_likelihood({x_.data(), n}, {y_.data(), n}, {theta_.data(), n},
                          {beams_.data(), static_cast<std::size_t>(nb)},
                          static_cast<float>(config_.laser_pose.x),
                          static_cast<float>(config_.laser_pose.y), {log_l_.data(), n});
  }
  const auto n = static_cast<std::size_t>(n_);
  if (config_.recovery_signal == RecoverySignal::kAverageLikelihood) {
    // Average likelihood (table 8.3 line 5), per beam so 30 and 360 beams give comparable scales:
    // w_avg = exp(logsumexp_i(log w_i + log l_i) / beams) with the prior normalised weights w_i.
    double max_l = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) max_l = std::max(max_l, log_l_[i]);
    double acc = 0.0;
    for (std::size_t i = 0; i < n; ++i) acc += w_[i] * std::exp(log_l_[i] - max_l);
    update_recovery_averages(std::exp((max_l + std::log(acc)) / nb));
  }
  // After a candidate search the kept N are weighted by the same scan as well (tried: uniform
  // weights instead gave the same 16/25 FR-079 global starts and failed the drawn-world sensor
  // reset test, so the simpler importance weighting stays).
  const double exponent = estimate_.concentrated ? 1.0 : config_.unlocalized_likelihood_exponent;
  for (std::size_t i = 0; i < n; ++i) log_w_[i] += exponent * log_l_[i];
  normalise_weights();
  ++stats_.updates;
  compute_estimate();  // on the weighted set, before resampling discards information
  if (config_.recovery_signal == RecoverySignal::kInlierFraction) {
    update_recovery_averages(
        inlier_fraction(estimate_.pose, {beams_.data(), static_cast<std::size_t>(nb)}));
  }
  // After the recovery signal: judged at the refined pose, a wrong place fits the scan better
  // and the sensor reset fired later (FR-079 kidnap: 2 failures in the first 17 trials).
  refine_estimate(scan, Pose2{});
  decide_localized(scan, Pose2{});
  if (ess_ < config_.resample_ess_fraction * n_) {
    resample();
    normalise_weights();
  }
  return UpdateResult::kUpdated;
}

}  // namespace sextant::particle_filter
