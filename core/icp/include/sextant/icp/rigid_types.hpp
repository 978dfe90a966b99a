#pragma once
// Fixed-size types shared by the 2D and 3D registration code.
//
// Frames: a transform named target_T_source maps a point expressed in the source frame into
// the target frame: p_target = R * p_source + t. Units: metres and radians throughout.
// Increments are parameterised as [translation; rotation]: 2D (tx, ty, theta), 3D (tx, ty, tz,
// wx, wy, wz) with w a rotation vector (axis * angle), applied on the left:
//   p'' = R(w) * p' + v       (p' = current estimate applied to the source point).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace sextant::icp {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;

template <int D>
using Mat = Eigen::Matrix<double, D, D>;

template <int D>
using Isometry = Eigen::Transform<double, D, Eigen::Isometry>;

// Degrees of freedom of a rigid motion in D dimensions: 3 in 2D, 6 in 3D.
template <int D>
inline constexpr int kDof = D == 2 ? 3 : 6;

template <int D>
using DofVec = Eigen::Matrix<double, kDof<D>, 1>;

template <int D>
using DofMat = Eigen::Matrix<double, kDof<D>, kDof<D>>;

// d(R(w) p)/dw at w = 0, i.e. the rotation columns of the Jacobian of a left increment.
// 2D: perp(p) = (-p_y, p_x);  3D: -[p]x (so that d(w x p)/dw = -[p]x).
template <int D>
[[nodiscard]] Eigen::Matrix<double, D, kDof<D> - D> rotation_jacobian(const Vec<D>& p) {
  Eigen::Matrix<double, D, kDof<D> - D> j;
  if constexpr (D == 2) {
    j << -p.y(), p.x();
  } else {
    j << 0.0, p.z(), -p.y(),  //
        -p.z(), 0.0, p.x(),   //
        p.y(), -p.x(), 0.0;
  }
  return j;
}

// The increment exp(delta) = (R(w), v) as an isometry (see the parameterisation above).
template <int D>
[[nodiscard]] Isometry<D> increment_to_isometry(const DofVec<D>& delta) {
  Isometry<D> t = Isometry<D>::Identity();
  if constexpr (D == 2) {
    t.linear() = Eigen::Rotation2D<double>(delta(2)).toRotationMatrix();
  } else {
    const Eigen::Vector3d w = delta.template tail<3>();
    const double angle = w.norm();
    if (angle > 0.0) t.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  }
  t.translation() = delta.template head<D>();
  return t;
}

// Rotation angle of R in radians, in [0, pi].
template <int D>
[[nodiscard]] double rotation_angle(const Mat<D>& r) {
  if constexpr (D == 2) {
    return std::abs(std::atan2(r(1, 0), r(0, 0)));
  } else {
    // angle = acos((trace - 1) / 2), clamped against rounding.
    const double c = std::clamp((r.trace() - 1.0) * 0.5, -1.0, 1.0);
    return std::acos(c);
  }
}

// Projects the rotation block back onto SO(D): chained products (pose * delta * ...) drift off
// orthonormality by rounding, and Isometry::inverse() (a transpose) amplifies that drift.
template <int D>
[[nodiscard]] Isometry<D> orthonormalized(const Isometry<D>& t) {
  Isometry<D> out = t;
  if constexpr (D == 2) {
    out.linear() = Eigen::Rotation2D<double>(std::atan2(t.linear()(1, 0), t.linear()(0, 0)))
                       .toRotationMatrix();
  } else {
    out.linear() = Eigen::Quaterniond(Mat<3>(t.linear())).normalized().toRotationMatrix();
  }
  return out;
}

}  // namespace sextant::icp
