#pragma once
// sextant::lidar_odometry results -> LCM messages (scan_registration_t, pose2d_t, pose3d_t).
//
// scan_registration_t carries T_reference_current = the core's delta (previous_T_current of the
// sensor). Covariance: the core's [translation; rotation] right-increment covariance in the
// current sensor frame goes to the message's (x, y, z, roll, pitch, yaw) rows/columns; in 3D the
// rotation-vector components are taken as roll, pitch, yaw (first order, exact for small
// rotations); in 2D only x, y, yaw are filled. Fallbacks leave it all zero ("unknown").
#include <cstdint>
#include <sextant/odometry2d_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/pose3d_t.hpp>
#include <sextant/scan_registration_t.hpp>

#include "sextant/lidar_odometry/lidar_odometry.hpp"

namespace sextant::icp_odometry {

// Where a step's motion came from (scan_registration_t::SOURCE_*):
//   registered -> ICP; first scan (core not yet initialised) -> NONE;
//   anything else (fallback, empty scan, map restarted) -> WHEEL_ODOMETRY when the core was given
//   an odometry guess, else CONSTANT_VELOCITY.
[[nodiscard]] std::int8_t motion_source(sextant::lidar_odometry::OdometryStatus status,
                                        bool first_scan, bool odometry_guess);

// Fills every numeric field of out (utime, reference_utime, dimension, motion, cov, source,
// degenerate, iterations, points, inlier_ratio, rmse); frame is left to the caller.
template <int D>
void fill_registration(const sextant::lidar_odometry::OdometryResult<D>& r, std::int8_t source,
                       std::int64_t utime, std::int64_t reference_utime,
                       sextant::scan_registration_t& out);

// 2D pose: x, y, theta in (-pi, pi]; covariance left as is.
void fill_pose2d(const Eigen::Isometry2d& t, std::int64_t utime, sextant::pose2d_t& out);
void fill_pose3d(const Eigen::Isometry3d& t, std::int64_t utime, sextant::pose3d_t& out);

// The covariance of the integrated 2D pose, accumulated from the per-scan motions and their
// covariances (first order). The sensor pose after scan k is W_k = W_(k-1) * delta_k, delta_k
// known up to a right increment eta_k ~ N(0, C_k) in the current sensor frame (the core's
// parameterisation, icp/rigid_types.hpp: exp(eta) = (R(eta_theta), eta_t)), so the right
// increment xi_k of W_k is xi_k = Ad(delta_k^-1) xi_(k-1) + eta_k with
// Ad(delta^-1) = [R^T, R^T J t; 0, 1] for delta = (R, t), J t = (-t_y, t_x):
//   P_k = Ad(delta_k^-1) P_(k-1) Ad(delta_k^-1)^T + C_k.
// The first scan's pose is exact (P_0 = 0); a step whose covariance is all zero (a
// constant-velocity fallback: unknown) adds nothing. Fixed-size: never allocates.
class PoseCovariance2 {
 public:
  void reset() noexcept { sensor_.setZero(); }
  // delta = previous_T_current of the sensor, cov its right-increment covariance [x, y, theta].
  void add(const Eigen::Isometry2d& delta, const Eigen::Matrix3d& cov) noexcept;
  // Right-increment covariance of the sensor pose, in the sensor frame.
  [[nodiscard]] const Eigen::Matrix3d& sensor() const noexcept { return sensor_; }
  // Covariance of (x, y, theta) of frame_T_base = frame_T_sensor * sensor_T_base, in frame
  // (the perturbation moved to base: Ad(sensor_T_base^-1), then rotated by frame_T_base).
  [[nodiscard]] Eigen::Matrix3d in_frame(const Eigen::Isometry2d& frame_T_base,
                                         const Eigen::Isometry2d& sensor_T_base) const noexcept;

 private:
  Eigen::Matrix3d sensor_ = Eigen::Matrix3d::Zero();
};

// The integrated pose as odometry: x, y, theta of frame_T_base (exactly fill_pose2d's), cov
// (row-major), v / omega = the base's forward motion / turn from previous_T_base over dt_s
// (0 when dt_s <= 0: the first scan). Strings are left to the caller.
void fill_odometry2d(const Eigen::Isometry2d& frame_T_base,
                     const Eigen::Isometry2d& previous_T_base, double dt_s,
                     const Eigen::Matrix3d& cov, std::int64_t utime, sextant::odometry2d_t& out);

extern template void fill_registration<2>(const sextant::lidar_odometry::OdometryResult<2>&,
                                          std::int8_t, std::int64_t, std::int64_t,
                                          sextant::scan_registration_t&);
extern template void fill_registration<3>(const sextant::lidar_odometry::OdometryResult<3>&,
                                          std::int8_t, std::int64_t, std::int64_t,
                                          sextant::scan_registration_t&);

}  // namespace sextant::icp_odometry
