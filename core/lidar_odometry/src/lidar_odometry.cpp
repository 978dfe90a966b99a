#include "sextant/lidar_odometry/lidar_odometry.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "sextant/lidar_odometry/odometry_fusion.hpp"

namespace sextant::lidar_odometry {

namespace {

using sextant::icp::DofMat;
using sextant::icp::Isometry;
using sextant::icp::kDof;

const LidarOdometryConfig& checked(const LidarOdometryConfig& c) {
  const std::string err = c.validate();
  if (!err.empty()) throw std::invalid_argument("LidarOdometryConfig: " + err);
  return c;
}

template <int D>
sextant::icp::IcpConfig icp_config(const LidarOdometryConfig& c) {
  sextant::icp::IcpConfig r;
  r.max_points = c.max_voxels * c.max_points_per_voxel;  // the map is the largest cloud
  r.method = c.method_for(D);
  r.max_correspondence_distance = c.initial_threshold;
  r.max_iterations = c.max_iterations;
  r.translation_epsilon = c.convergence_epsilon;
  r.rotation_epsilon = c.convergence_epsilon;
  r.kernel = sextant::icp::RobustKernel::kGemanMcClure;  // KISS-ICP's kernel
  r.kernel_scale = c.initial_threshold / 9.0;            // sigma / 3 with sigma = threshold / 3
  r.voxel_size = 0.0;                                    // scans and map are voxelised here
  r.normal_neighbors = D == 2 ? 6 : 10;
  r.detect_degeneracy = true;
  r.min_correspondences = 10;
  return r;
}

// Covariance of a left increment on world_T_sensor (ICP's output) mapped to a right increment
// in the sensor frame: Cov_b = A^-1 Cov_w A^-T with A = left_from_right(t) (odometry_fusion.hpp).
template <int D>
DofMat<D> to_sensor_frame(const DofMat<D>& cov_world, const Isometry<D>& t) {
  const DofMat<D> inv = left_from_right<D>(t).inverse();  // fixed-size: closed form, no allocation
  const DofMat<D> c = inv * cov_world * inv.transpose();
  return 0.5 * (c + c.transpose());
}

}  // namespace

template <int D>
LidarOdometry<D>::LidarOdometry(const LidarOdometryConfig& config)
    : config_(checked(config)),
      registration_(icp_config<D>(config)),
      filter_(config.max_scan_points),
      map_(config.voxel_size, config.max_voxels, config.max_points_per_voxel),
      threshold_(config.initial_threshold, config.min_motion, config.max_range),
      cropped_(config.max_scan_points),
      frame_(config.max_scan_points),
      source_(config.max_scan_points),
      world_(config.max_scan_points),
      map_points_(config.max_voxels * config.max_points_per_voxel) {}

template <int D>
OdometryResult<D> LidarOdometry<D>::step(std::span<const Vec> scan, const Iso* predicted_delta) {
  OdometryResult<D> res;
  ++counters_.scans;
  const bool have_odometry = predicted_delta != nullptr && predicted_delta->matrix().allFinite();
  const Iso prediction = have_odometry ? *predicted_delta : last_delta_;
  const bool fuse = have_odometry && config_.fuse_odometry;
  const Iso guess =
      initialized_ ? sextant::icp::orthonormalized<D>(Iso(pose_ * prediction)) : Iso::Identity();

  // 1. Crop (and decimate over capacity, as in icp::Registration).
  const double min2 = config_.min_range * config_.min_range,
               max2 = config_.max_range * config_.max_range;
  auto valid = [&](const Vec& p) {
    if (!p.allFinite()) return false;
    const double r2 = p.squaredNorm();
    return r2 >= min2 && r2 <= max2;
  };
  std::size_t n_valid = 0;
  for (const Vec& p : scan) n_valid += valid(p) ? 1 : 0;
  const std::size_t cap = cropped_.size();
  const std::size_t stride = n_valid > cap ? (n_valid + cap - 1) / cap : 1;
  std::size_t n = 0, k = 0;
  for (const Vec& p : scan) {
    if (valid(p) && k++ % stride == 0) cropped_[n++] = p;
  }
  counters_.scan_points_over_limit += n_valid - n;
  const std::size_t n_frame = filter_.apply(std::span<const Vec>(cropped_.data(), n),
                                            config_.map_voxel_ratio * config_.voxel_size, frame_);
  const std::size_t n_source =
      filter_.apply(std::span<const Vec>(frame_.data(), n_frame),
                    config_.source_voxel_ratio * config_.voxel_size, source_);
  res.scan_points = n_source;

  Iso estimate = guess;
  if (n_source == 0) {
    res.status = OdometryStatus::kEmptyScan;
    ++counters_.empty_scans;
  } else if (!initialized_ || map_.empty()) {
    res.status = OdometryStatus::kInitialized;
  } else {
    // 3. Adaptive gate: 3 sigma, kernel sigma / 3.
    const double sigma = threshold_.sigma();
    res.threshold = std::max(3.0 * sigma, config_.min_threshold);
    registration_.set_max_correspondence_distance(res.threshold);
    registration_.set_kernel_scale(std::max(sigma, config_.min_threshold / 3.0) / 3.0);
    const auto r = registration_.align(std::span<const Vec>(source_.data(), n_source), guess);
    res.registration = r.status;
    res.iterations = r.iterations;
    res.inlier_ratio = r.inlier_ratio;
    res.degenerate = r.degenerate;
    res.rmse = r.rmse;
    if (r.degenerate) ++counters_.degenerate;
    // A degenerate registration is fused (its weak directions follow the odometry); without
    // odometry to fuse it falls back when fallback_on_degenerate says so.
    bool ok = r.status == sextant::icp::RegistrationStatus::kOk &&
              r.inlier_ratio >= config_.min_inlier_ratio &&
              !(config_.fallback_on_degenerate && r.degenerate && !fuse);
    if (r.status == sextant::icp::RegistrationStatus::kOk) {
      // Sanity gate: how far ICP moved the pose away from the prediction.
      const Iso correction(guess.inverse() * r.transform);
      res.correction = correction.translation().norm();
      res.correction_angle = std::abs(sextant::icp::rotation_angle<D>(correction.linear()));
      res.jump_rejected =
          (config_.max_correction > 0.0 && res.correction > config_.max_correction) ||
          (config_.max_correction_angle > 0.0 &&
           res.correction_angle > config_.max_correction_angle);
      if (ok && res.jump_rejected) {
        ok = false;
        ++counters_.rejected_jumps;
      }
    }
    if (ok) {
      // Both inputs' covariances carry covariance_scale: the fused motion does not depend on it,
      // the published covariance is proportional to it.
      const double k = config_.covariance_scale;
      DofMat<D> cov_world = k * config_.scan_covariance_scale * r.covariance;
      if (fuse) {
        // Information-weighted combination of the prediction and the scan (odometry_fusion.hpp).
        const DofMat<D> a = left_from_right<D>(guess);
        const DofMat<D> prior = k * a * wheel_covariance<D>(prediction, config_) * a.transpose();
        const auto f = fuse_increment<D>(prior, left_increment<D>(guess, r.transform),
                                         r.information / (k * config_.scan_covariance_scale));
        estimate = sextant::icp::orthonormalized<D>(
            Iso(sextant::icp::increment_to_isometry<D>(f.x) * guess));
        cov_world = f.covariance;
        res.fused = true;
      } else {
        estimate = r.transform;
      }
      res.status = OdometryStatus::kRegistered;
      ++counters_.registered;
      threshold_.update<D>(prediction, Iso(guess.inverse() * estimate));
      // The delta's covariance: the left-increment covariance on the pose, expressed as a
      // right increment (the previous pose is taken as exact, as KISS-ICP's odometry does).
      res.covariance = to_sensor_frame<D>(cov_world, estimate);
    } else {
      res.status = OdometryStatus::kFallback;
      ++counters_.fallbacks;
    }
  }

  // 5. Update the state and the map (not for empty scans).
  res.delta = initialized_ ? Iso(pose_.inverse() * estimate) : Iso::Identity();
  if (res.status != OdometryStatus::kEmptyScan || initialized_) {
    last_delta_ = sextant::icp::orthonormalized<D>(res.delta);
    pose_ = sextant::icp::orthonormalized<D>(estimate);
  }
  if (res.status != OdometryStatus::kEmptyScan) {
    initialized_ = true;
    for (std::size_t i = 0; i < n_frame; ++i) world_[i] = pose_ * frame_[i];
    const std::size_t refused_before = map_.refused_points();
    map_.add(std::span<const Vec>(world_.data(), n_frame));
    counters_.map_points_refused += map_.refused_points() - refused_before;
    map_.remove_far(pose_.translation(), config_.local_map_radius);
    const std::size_t n_map = map_.gather(map_points_);
    (void)registration_.set_target(std::span<const Vec>(map_points_.data(), n_map));
  }
  if (initialized_ && res.status != OdometryStatus::kRegistered &&
      res.status != OdometryStatus::kInitialized && have_odometry)
    res.covariance = config_.covariance_scale * wheel_covariance<D>(prediction, config_);
  res.pose = pose_;
  res.map_points = registration_.target_points().size();
  return res;
}

template class LidarOdometry<2>;
template class LidarOdometry<3>;

}  // namespace sextant::lidar_odometry
