#pragma once
// sextant::lidar_odometry results -> LCM messages (scan_registration_t, pose2d_t, pose3d_t).
//
// scan_registration_t carries T_reference_current = the core's delta (previous_T_current of the
// sensor). Covariance: the core's [translation; rotation] right-increment covariance in the
// current sensor frame goes to the message's (x, y, z, roll, pitch, yaw) rows/columns; in 3D the
// rotation-vector components are taken as roll, pitch, yaw (first order, exact for small
// rotations); in 2D only x, y, yaw are filled. Fallbacks leave it all zero ("unknown").
#include <cstdint>
#include <sextant/pose2d_t.hpp>
#include <sextant/pose3d_t.hpp>
#include <sextant/scan_registration_t.hpp>

#include "sextant/lidar_odometry/lidar_odometry.hpp"

namespace sextant::icp_odometry {

// Where a step's motion came from (scan_registration_t::SOURCE_*):
//   registered -> ICP; first scan (core not yet initialised) -> NONE;
//   anything else (fallback, empty scan, map restarted) -> WHEEL_ODOMETRY when the core was given
//   an odometry guess, else CONSTANT_VELOCITY.
[[nodiscard]] std::int8_t motion_source(sextant::lidar_odometry::OdometryStatus status, bool first_scan,
                                        bool odometry_guess);

// Fills every numeric field of out (utime, reference_utime, dimension, motion, cov, source,
// degenerate, iterations, points, inlier_ratio, rmse); frame is left to the caller.
template <int D>
void fill_registration(const sextant::lidar_odometry::OdometryResult<D>& r, std::int8_t source, std::int64_t utime,
                       std::int64_t reference_utime, sextant::scan_registration_t& out);

// 2D pose: x, y, theta in (-pi, pi]; covariance left as is.
void fill_pose2d(const Eigen::Isometry2d& t, std::int64_t utime, sextant::pose2d_t& out);
void fill_pose3d(const Eigen::Isometry3d& t, std::int64_t utime, sextant::pose3d_t& out);

extern template void fill_registration<2>(const sextant::lidar_odometry::OdometryResult<2>&, std::int8_t, std::int64_t,
                                          std::int64_t, sextant::scan_registration_t&);
extern template void fill_registration<3>(const sextant::lidar_odometry::OdometryResult<3>&, std::int8_t, std::int64_t,
                                          std::int64_t, sextant::scan_registration_t&);

}  // namespace sextant::icp_odometry
