#pragma once
// Lidar odometry by scan-to-local-map ICP (KISS-ICP's pipeline, 2D for planar lidar or 3D):
//   1. crop the scan to [min_range, max_range]; voxelise at map_voxel_ratio v (map update,
//      0.5) and source_voxel_ratio v (registration source; 0.5 default, 3D users set 1.5),
//      v = voxel_size;
//   2. predict: pose * (wheel-odometry delta if given, else the last delta: constant velocity);
//   3. ICP of the source onto the local voxel map, gated at 3 sigma (adaptive threshold) with a
//      Geman-McClure kernel of scale sigma / 3, point-to-line in 2D / point-to-point in 3D
//      unless config.method says otherwise; with wheel odometry, the result is fused with the
//      prediction by information (odometry_fusion.hpp): weak directions follow the odometry;
//   4. a scan that does not register (too few points, low inlier ratio, degenerate, failure,
//      or a result farther than max_correction from the prediction) keeps the prediction and
//      says so in the result;
//   5. add the 0.5 v points at the new pose, drop voxels beyond local_map_radius.
//
// Frames: the world frame is the sensor frame of the first scan. pose = world_T_sensor,
// delta = previous_T_current. Scans are points in the sensor frame [m].
// Memory: everything sized at construction from the config; step() never allocates, never
// throws. One instance per thread.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "sextant/icp/registration.hpp"
#include "sextant/icp/voxel_filter.hpp"
#include "sextant/lidar_odometry/adaptive_threshold.hpp"
#include "sextant/lidar_odometry/lidar_odometry_config.hpp"
#include "sextant/lidar_odometry/voxel_map.hpp"

namespace sextant::lidar_odometry {

enum class OdometryStatus : std::uint8_t {
  kInitialized,  // first scan: pose = identity (or the prediction), map started
  kRegistered,   // ICP result accepted
  kFallback,     // registration rejected: pose = prediction (see registration / degenerate)
  kEmptyScan,    // no valid point in the scan: pose = prediction, map unchanged
};

[[nodiscard]] constexpr std::string_view to_string(OdometryStatus s) {
  switch (s) {
    case OdometryStatus::kInitialized:
      return "initialized";
    case OdometryStatus::kRegistered:
      return "registered";
    case OdometryStatus::kFallback:
      return "fallback_to_prediction";
    case OdometryStatus::kEmptyScan:
      return "empty_scan";
  }
  return "unknown";
}

template <int D>
struct OdometryResult {
  OdometryStatus status = OdometryStatus::kInitialized;
  sextant::icp::RegistrationStatus registration = sextant::icp::RegistrationStatus::kOk;
  sextant::icp::Isometry<D> pose = sextant::icp::Isometry<D>::Identity();   // world_T_sensor
  sextant::icp::Isometry<D> delta = sextant::icp::Isometry<D>::Identity();  // previous_T_current
  // Covariance of delta as a right increment in the current sensor frame, [translation;
  // rotation] (icp/rigid_types.hpp) [m^2, m rad, rad^2]: of the fused motion when fused, else
  // the scaled registration covariance; for a fallback or empty scan with odometry, the wheel
  // model's; zero for the first scan and for a fallback without odometry.
  sextant::icp::DofMat<D> covariance = sextant::icp::DofMat<D>::Zero();
  // The motion is the information-weighted combination of the scan and the odometry.
  bool fused = false;
  bool degenerate = false;
  // The registration moved the pose more than max_correction / max_correction_angle from the
  // prediction and was rejected (status kFallback).
  bool jump_rejected = false;
  // |t| [m] and rotation angle [rad] of prediction^-1 * ICP estimate (0 when ICP did not run),
  // reported also for rejected results.
  double correction = 0.0;
  double correction_angle = 0.0;
  double rmse = 0.0;       // [m] of the final ICP correspondences (0 when ICP did not run)
  double threshold = 0.0;  // [m] correspondence gate used (3 sigma)
  int iterations = 0;
  double inlier_ratio = 0.0;
  std::size_t scan_points = 0;  // after cropping and voxelisation (registration source)
  std::size_t map_points = 0;   // map size after this step
};

// Running counters, e.g. for a daemon's status message.
struct OdometryCounters {
  std::size_t scans = 0;
  std::size_t registered = 0;
  std::size_t fallbacks = 0;
  std::size_t empty_scans = 0;
  std::size_t degenerate = 0;
  std::size_t rejected_jumps = 0;          // of fallbacks: registration beyond max_correction
  std::size_t scan_points_over_limit = 0;  // points dropped because of max_scan_points
  std::size_t map_points_refused = 0;      // points refused by a full map
};

template <int D>
class LidarOdometry {
 public:
  using Vec = sextant::icp::Vec<D>;
  using Iso = sextant::icp::Isometry<D>;

  // Throws std::invalid_argument naming the field when config.validate() fails.
  explicit LidarOdometry(const LidarOdometryConfig& config);

  // Processes one scan. predicted_delta: previous_T_current from wheel odometry, or nullptr
  // for the constant-velocity prediction.
  [[nodiscard]] OdometryResult<D> step(std::span<const Vec> scan,
                                       const Iso* predicted_delta = nullptr);

  [[nodiscard]] const Iso& pose() const noexcept { return pose_; }
  [[nodiscard]] const OdometryCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const LidarOdometryConfig& config() const noexcept { return config_; }

 private:
  LidarOdometryConfig config_;
  sextant::icp::Registration<D> registration_;
  sextant::icp::VoxelFilter<D> filter_;
  VoxelMap<D> map_;
  AdaptiveThreshold threshold_;
  std::vector<Vec> cropped_, frame_, source_, world_, map_points_;
  Iso pose_ = Iso::Identity();
  Iso last_delta_ = Iso::Identity();
  bool initialized_ = false;
  OdometryCounters counters_;
};

extern template class LidarOdometry<2>;
extern template class LidarOdometry<3>;

}  // namespace sextant::lidar_odometry
