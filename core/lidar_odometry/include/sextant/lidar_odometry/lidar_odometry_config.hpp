#pragma once
// Configuration of sextant::lidar_odometry::LidarOdometry<D> (scan-to-local-map ICP with an
// adaptive correspondence threshold, after KISS-ICP: Vizzo et al., RA-L 2023).
// Units: metres, radians. No random choices: outputs are a pure function of inputs + config.
#include <cstddef>
#include <optional>
#include <string>

#include "sextant/icp/icp_config.hpp"

namespace sextant::lidar_odometry {

struct LidarOdometryConfig {
  // Points per scan kept after range cropping (larger scans are stride-decimated, counted).
  // 2048 covers a 361-beam planar scan; raise for 3D sweeps.
  std::size_t max_scan_points = 2048;
  // Beams nearer than min_range or farther than max_range are dropped [m]. 15 m: measured with
  // sextant-lidar-odometry-eval (tools/icp_tools/README.md), 15 m beats 30 m on FR-079 (1 m
  // segments 0.449 vs 0.497 of the wheel error) and matches it on Intel (0.339 both, heading
  // 0.121 vs 0.127); long beams graze walls at shallow angles. 81.8 m is CARMEN's no-return value.
  double min_range = 0.1;
  double max_range = 15.0;
  // Map voxel edge [m]. KISS-ICP uses max_range / 100 outdoors; 0.1 m suits indoor planar
  // scans (tuned on intel.clf, see tools/icp_tools README).
  double voxel_size = 0.1;
  // Registration source voxel = source_voxel_ratio * voxel_size, map points at map_voxel_ratio *
  // voxel_size. KISS-ICP uses 1.5 and 0.5 for 3D sweeps; a planar scan has few points, and a
  // 0.5 source (0.05 m) measured better on Intel and FR-079 (1 m segments, ratio to the wheel
  // error). 3D users (icp-odometry --mode 3d, sextant-lidar3d-odometry-eval) set 1.5.
  double source_voxel_ratio = 0.5;
  double map_voxel_ratio = 0.5;
  // Points stored per map voxel. KISS-ICP uses 20 for 3D sweeps; 5 is as accurate on planar
  // scans (intel.clf, first 1500 scans) and keeps the per-scan map kd-tree small.
  std::size_t max_points_per_voxel = 5;
  // Map capacity in voxels; voxels farther than local_map_radius from the current position
  // are dropped each scan. New voxels beyond capacity are refused and counted.
  // Measured with sextant-lidar-odometry-eval (tools/icp_tools/README.md): 20000 voxels and a
  // 30 m radius filled up on intel.clf (395,579 points refused, a stale map, 1 m segment error
  // 0.20 m); 100000 voxels within 15 m refuse nothing there or on fr079.clf, and the smaller map
  // cuts the per-scan kd-tree build (Intel 1 m error 0.04 m, 2.7 ms CPU per scan).
  std::size_t max_voxels = 100000;
  double local_map_radius = 15.0;
  // Adaptive threshold (KISS-ICP eq. 3-5): sigma from the model deviation of past scans,
  // correspondences gated at 3 sigma, kernel scale sigma / 3. Before the first sample, and
  // whenever the robot moved less than min_motion between scans, initial_threshold is kept.
  double initial_threshold = 2.0;  // [m] KISS-ICP default
  // [m] KISS-ICP uses 0.1 m for 10 Hz vehicles; an indoor robot at 5 Hz moves ~0.05 m per
  // scan, so with 0.1 the gate would never adapt (checked on intel.clf).
  double min_motion = 0.02;
  // Floor on the gate [m]: sigma can become tiny after many perfect predictions (2D scans of
  // a parked robot); 2 * voxel_size keeps correspondences reachable.
  double min_threshold = 0.2;
  // ICP residual; unset = the dimension's default (method_for): point-to-line in 2D,
  // point-to-point in 3D (KISS-ICP: point-to-point, Geman-McClure kernel, 500 iterations, 1e-4).
  // 2D default measured with sextant-lidar-odometry-eval (tools/icp_tools/README.md): on the
  // 1 m / 10 m segments of intel.clf and fr079.clf point-to-line keeps all eight ratios to the
  // wheel error <= 1/3, point-to-point misses FR-079's 1 m translation (0.342).
  std::optional<sextant::icp::IcpMethod> method;
  int max_iterations = 100;
  double convergence_epsilon = 1e-4;
  // A registration whose final pairs cover less than this fraction of the scan, or that is
  // degenerate and not fused (no odometry, or fuse_odometry off), falls back to the prediction
  // (counted, flagged in the result).
  double min_inlier_ratio = 0.3;
  bool fallback_on_degenerate = true;
  // Sanity gate on the registration: a result that moves the pose farther than this from the
  // prediction (|t(prediction^-1 * estimate)| [m], or its rotation angle [rad]) is rejected,
  // falls back to the prediction and is counted (OdometryCounters::rejected_jumps). ICP in a
  // repetitive building can converge onto a wrong wall; a planar robot at 5 Hz does not move
  // 1 m or 30 deg more than its odometry says between two scans. Measured on intel.clf /
  // fr079.clf with the embedded-odometry guess: the largest accepted correction is far below
  // (tools/icp_tools/README.md). <= 0 disables the gate.
  double max_correction = 1.0;
  double max_correction_angle = 0.5;

  // Fusion with the wheel-odometry prediction (used when step() is given a predicted delta):
  // the registered pose is the information-weighted combination of the prediction (covariance
  // from the wheel model below) and the scan (information H / sigma^2 of the final point-to-line
  // registration, divided by scan_covariance_scale). Directions the scan does not constrain,
  // such as a corridor's axis, follow the odometry; constrained ones follow the scan. A
  // degenerate registration is fused, not a fallback. Off: the ICP estimate as it is.
  bool fuse_odometry = true;
  // Wheel model of one prediction step delta = (t, theta), as a right increment in the sensor
  // frame: per translation axis sigma^2 = (odometry_translation_noise |t|)^2 +
  // odometry_translation_floor^2; heading sigma^2 = (odometry_rotation_noise theta)^2 +
  // (odometry_rotation_per_metre |t|)^2 + odometry_rotation_floor^2 (the alpha model of
  // Thrun et al., Probabilistic Robotics, sec. 5.4). Set a priori (10 % of the distance and of the
  // turn, 0.05 rad per metre, 5 mm / 5 mrad per scan), not fitted to any log.
  double odometry_translation_noise = 0.1;    // [m/m]
  double odometry_rotation_noise = 0.1;       // [rad/rad]
  double odometry_rotation_per_metre = 0.05;  // [rad/m]
  double odometry_translation_floor = 0.005;  // [m]
  double odometry_rotation_floor = 0.005;     // [rad]
  // Relative weight of the scan: its covariance sigma^2 H^-1 is multiplied by this before fusion
  // (larger = more weight to the odometry). 1 was chosen leave-one-out from {0.3, 1, 3, 30} on
  // the Radish Intel, FR-079 and MIT CSAIL logs: every pair of two logs picks 1
  // (tools/icp_tools/README.md).
  double scan_covariance_scale = 1.0;
  // Calibration of the published covariance: sigma^2 H^-1 counts every correspondence as
  // independent and the wheel model is a guess, so both are multiplied by this factor. The fused
  // motion does not depend on it (both information matrices scale alike); the covariance is
  // proportional to it, the NEES inversely. 64: the factor that brings the mean NEES over the
  // reference steps of Intel and FR-079 to 3 (geometric mean of the two logs' factors, 17 and
  // 237); the CSAIL figure is out-of-sample (tools/icp_tools/README.md).
  // Calibrated on planar scans only; 3D users calibrate their own.
  double covariance_scale = 64.0;

  // The ICP residual used by LidarOdometry<dimension>: method if set, else point-to-line for
  // dimension 2 and point-to-point otherwise.
  [[nodiscard]] sextant::icp::IcpMethod method_for(int dimension) const noexcept {
    if (method) return *method;
    return dimension == 2 ? sextant::icp::IcpMethod::kPointToPlane
                          : sextant::icp::IcpMethod::kPointToPoint;
  }

  // "" when valid, else an error naming the first bad field.
  [[nodiscard]] std::string validate() const;
};

}  // namespace sextant::lidar_odometry
