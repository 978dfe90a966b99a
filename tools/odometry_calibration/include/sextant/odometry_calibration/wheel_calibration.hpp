#pragma once
// Least-squares calibration of a differential-drive base's wheel radii and track width from
// encoder counts and a reference motion (ground truth, or scan matching), after Antonelli,
// Chiaverini & Fusco, "A calibration method for odometry of mobile robots based on the
// least-squares technique: theory and experimental validation", IEEE T-RO 21(5), 2005
// (the linear two-stage formulation; UMBmark, Borenstein & Feng 1996, is the classic square-
// path test of the same two error sources: unequal radii and the effective track width).
//
// Model (wheel angles phi = 2 pi n / N from count deltas n, N counts per revolution):
//   dth = k_r dphi_r - k_l dphi_l,   k = r / b                          (heading, linear in k)
//   ds  = (r_r dphi_r + r_l dphi_l) / 2                                 (arc length, linear in r)
// The run is cut into segments of `segment_seconds`; each gives
//   stage 1: sum(dth) = heading change of the reference                -> (k_r, k_l)
//   stage 2: displacement of the reference in the segment's start frame
//            = sum_j ds_j * sinc(dth_j / 2) * (cos, sin)(th_j + dth_j / 2), with th_j, dth_j
//            from stage 1 and ds = b (k_r dphi_r + k_l dphi_l) / 2: linear in b    -> b
// and r_r = k_r b, r_l = k_l b (the ratio of the radii comes from the heading, the scale from
// the distances, as in Antonelli et al.; fitting both radii to the displacements instead is
// ill-conditioned when the robot mostly drives straight). Uncertainties: the least-squares
// covariance s^2 (A^T A)^-1, s^2 = residual sum of squares / (rows - parameters), per stage,
// propagated to the radii to first order with the stages treated as independent.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace sextant::odometry_calibration {

// One sample: cumulative, unwrapped counts (fractional when interpolated) and the reference
// pose of the base (x, y [m], theta [rad]) in any fixed frame, at the same time.
struct CalibrationSample {
  std::int64_t utime = 0;          // [us]
  double left = 0.0, right = 0.0;  // [counts]
  Eigen::Vector3d reference{0, 0, 0};
};

struct CalibrationOptions {
  double ticks_per_revolution = 2000.0;
  double segment_seconds = 2.0;  // [s] length of one least-squares segment
  // Segments whose reference rotates less than this and moves less than min_segment_distance
  // carry no information (the robot stood still) and are skipped.
  double min_segment_distance = 0.05;  // [m]
  double min_segment_rotation = 0.05;  // [rad]
};

struct CalibrationResult {
  double left_wheel_radius = 0.0, right_wheel_radius = 0.0, track_width = 0.0;  // [m]
  double left_wheel_radius_sigma = 0.0, right_wheel_radius_sigma = 0.0, track_width_sigma = 0.0;
  int segments = 0;           // used
  double heading_rms = 0.0;   // [rad] stage-1 residual per segment
  double position_rms = 0.0;  // [m] stage-2 residual per segment and axis
};

// "" on success, else why not (too few segments, no rotation in the data, non-finite input).
[[nodiscard]] std::string calibrate(const std::vector<CalibrationSample>& samples,
                                    const CalibrationOptions& options, CalibrationResult& out);

}  // namespace sextant::odometry_calibration
