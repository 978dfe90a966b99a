#pragma once
// Fusion of a scan registration with a wheel-odometry prediction (information form).
//
// Both are expressed as left increments x = [v; w] on the predicted pose `guess` (world_T_sensor),
// in the parameterisation of icp/rigid_types.hpp: exp(x) * guess. The prediction is x = 0 with
// covariance P (the wheel model, mapped from the sensor frame); the scan says x = z with
// information S (H / sigma^2 of the final registration, possibly rank-deficient). The combination
// minimising x^T P^-1 x + (x - z)^T S (x - z) is
//   x* = (P^-1 + S)^-1 S z,   Cov(x*) = (P^-1 + S)^-1,
// so along an eigenvector of S with eigenvalue 0 (a corridor's axis) x* keeps the prediction and
// where S >> P^-1 it takes the scan. Fixed-size Eigen only: no allocation.
#include <Eigen/Cholesky>
#include <cmath>

#include "sextant/icp/rigid_types.hpp"
#include "sextant/lidar_odometry/lidar_odometry_config.hpp"

namespace sextant::lidar_odometry {

// A such that T exp_right(d) = exp_left(A d) T (left increment in the world frame from a right
// increment in the sensor frame): A = [[R, -Jr(t) Rw], [0, Rw]], Jr = icp::rotation_jacobian,
// Rw = R in 3D and 1 in 2D.
template <int D>
[[nodiscard]] sextant::icp::DofMat<D> left_from_right(const sextant::icp::Isometry<D>& t) {
  sextant::icp::DofMat<D> a = sextant::icp::DofMat<D>::Zero();
  a.template topLeftCorner<D, D>() = t.linear();
  if constexpr (D == 2) {
    a.template topRightCorner<2, 1>() = -sextant::icp::rotation_jacobian<2>(t.translation());
    a(2, 2) = 1.0;
  } else {
    a.template topRightCorner<3, 3>() =
        -sextant::icp::rotation_jacobian<3>(t.translation()) * t.linear();
    a.template bottomRightCorner<3, 3>() = t.linear();
  }
  return a;
}

// Covariance of a wheel-odometry step delta (previous_T_current) as a right increment in the
// current sensor frame, [translation; rotation] (LidarOdometryConfig's wheel model): diagonal.
template <int D>
[[nodiscard]] sextant::icp::DofMat<D> wheel_covariance(const sextant::icp::Isometry<D>& delta,
                                                       const LidarOdometryConfig& c) {
  constexpr int kR = sextant::icp::kDof<D> - D;
  const double dist = delta.translation().norm();
  const double angle = sextant::icp::rotation_angle<D>(delta.linear());
  const double st = c.odometry_translation_noise * dist;
  const double sr = c.odometry_rotation_noise * angle;
  const double srt = c.odometry_rotation_per_metre * dist;
  sextant::icp::DofVec<D> var;
  var.template head<D>().setConstant(st * st +
                                     c.odometry_translation_floor * c.odometry_translation_floor);
  var.template tail<kR>().setConstant(sr * sr + srt * srt +
                                      c.odometry_rotation_floor * c.odometry_rotation_floor);
  return var.asDiagonal();
}

// The left increment z with exp(z) * from = to, exactly, in rigid_types.hpp's parameterisation.
template <int D>
[[nodiscard]] sextant::icp::DofVec<D> left_increment(const sextant::icp::Isometry<D>& from,
                                                     const sextant::icp::Isometry<D>& to) {
  const sextant::icp::Isometry<D> d(to * from.inverse());
  sextant::icp::DofVec<D> z;
  z.template head<D>() = d.translation();
  if constexpr (D == 2) {
    z(2) = std::atan2(d.linear()(1, 0), d.linear()(0, 0));
  } else {
    const Eigen::AngleAxisd aa(Eigen::Matrix3d(d.linear()));
    z.template tail<3>() = aa.angle() * aa.axis();
  }
  return z;
}

template <int D>
struct FusedIncrement {
  sextant::icp::DofVec<D> x = sextant::icp::DofVec<D>::Zero();  // left increment on the prediction
  sextant::icp::DofMat<D> covariance = sextant::icp::DofMat<D>::Zero();  // of x (world frame, left)
};

// x* and Cov(x*) above; prior_covariance (positive definite) and scan_information in the same
// left-increment frame.
template <int D>
[[nodiscard]] FusedIncrement<D> fuse_increment(const sextant::icp::DofMat<D>& prior_covariance,
                                               const sextant::icp::DofVec<D>& scan_increment,
                                               const sextant::icp::DofMat<D>& scan_information) {
  using M = sextant::icp::DofMat<D>;
  const M prior_information = prior_covariance.ldlt().solve(M::Identity());
  M total = prior_information + scan_information;
  total = 0.5 * (total + total.transpose());
  FusedIncrement<D> f;
  f.covariance = total.ldlt().solve(M::Identity());
  f.covariance = 0.5 * (f.covariance + f.covariance.transpose());
  f.x = f.covariance * (scan_information * scan_increment);
  return f;
}

}  // namespace sextant::lidar_odometry
