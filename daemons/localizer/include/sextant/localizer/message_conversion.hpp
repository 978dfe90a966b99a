#pragma once
// LCM message <-> particle-filter conversions of the localizer daemon. None allocates once the
// output messages have been reserved (reserve_particle_set) and their strings assigned.
#include <Eigen/Core>
#include <cstdint>
#include <sextant/laser_scan_t.hpp>
#include <sextant/particle_set_t.hpp>
#include <sextant/pose2d_t.hpp>

#include "sextant/particle_filter/particle_filter.hpp"

namespace sextant::localizer {

// The filter's view of a scan (ranges not copied: valid while `scan` is).
[[nodiscard]] particle_filter::ScanView scan_view(const sextant::laser_scan_t& scan) noexcept;

// Why a scan's geometry cannot be used, or nullptr: angle_min / angle_increment not finite,
// angle_increment 0 with more than one beam, |angle_min| > 2 pi, a field of view
// |angle_increment| (n - 1) beyond 2 pi, range_min not finite or < 0, range_max NaN or
// <= range_min. The caller drops and counts such scans.
[[nodiscard]] const char* scan_geometry_problem(const sextant::laser_scan_t& scan) noexcept;

// The map -> odom correction of an estimate: the pose of the odom frame in the map frame,
// map_pose (+) odometry_pose^-1, so that map_pose = correction (+) odometry_pose.
[[nodiscard]] particle_filter::Pose2 map_to_odom(
    const particle_filter::Pose2& map_pose, const particle_filter::Pose2& odometry_pose) noexcept;

// Writes pose (map frame) and covariance (row-major, x [m], y [m], theta [rad]) into `out`;
// frame/child_frame are the caller's (assign them once).
void fill_pose(std::int64_t utime, const particle_filter::Pose2& pose,
               const Eigen::Matrix3d& covariance, sextant::pose2d_t& out) noexcept;

// Reserves the particle arrays of `out` for `max_published` particles.
void reserve_particle_set(int max_published, sextant::particle_set_t& out);

// At most `max_published` particles of `filter`, taken at evenly spaced indices
// floor((i + 0.5) n / m), weights rescaled to sum 1 (uniform if they sum to 0). `out` must have
// been reserved for `max_published`. The mode fields are the filter's estimate (`localized` as
// the core reports it; the daemon overrides it with its own, stricter, status value).
void fill_particle_set(std::int64_t utime, const particle_filter::ParticleFilter& filter,
                       int max_published, sextant::particle_set_t& out) noexcept;

// The initial pose of an INITIAL_POSE message: false (counted by the caller) if the pose is not
// finite or the covariance is neither all zero (then `default_cov` is used) nor symmetric
// positive definite.
[[nodiscard]] bool initial_pose(const sextant::pose2d_t& msg, const Eigen::Matrix3d& default_cov,
                                particle_filter::Pose2& pose, Eigen::Matrix3d& cov) noexcept;

}  // namespace sextant::localizer
