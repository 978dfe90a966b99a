#include "sextant/icp_odometry/registration_message.hpp"

#include <cmath>

namespace sextant::icp_odometry {

namespace lo = sextant::lidar_odometry;
using Msg = sextant::scan_registration_t;

std::int8_t motion_source(lo::OdometryStatus status, bool first_scan, bool odometry_guess) {
  if (status == lo::OdometryStatus::kRegistered) return Msg::SOURCE_ICP;
  if (first_scan) return Msg::SOURCE_NONE;
  return odometry_guess ? Msg::SOURCE_WHEEL_ODOMETRY : Msg::SOURCE_CONSTANT_VELOCITY;
}

namespace {
// rmse exists in OdometryResult only once the core reports it; 0 until then.
template <class R>
float result_rmse(const R& r) {
  if constexpr (requires { r.rmse; }) {
    return static_cast<float>(r.rmse);
  } else {
    return 0.0f;
  }
}
}  // namespace

template <int D>
void fill_registration(const lo::OdometryResult<D>& r, std::int8_t source, std::int64_t utime,
                       std::int64_t reference_utime, Msg& out) {
  out.utime = utime;
  out.reference_utime = reference_utime;
  out.dimension = static_cast<std::int8_t>(D);
  for (double& c : out.cov) c = 0.0;
  if constexpr (D == 2) {
    out.translation[0] = r.delta.translation().x();
    out.translation[1] = r.delta.translation().y();
    out.translation[2] = 0.0;
    const double yaw = std::atan2(r.delta.linear()(1, 0), r.delta.linear()(0, 0));
    out.orientation[0] = std::cos(yaw / 2.0);
    out.orientation[1] = 0.0;
    out.orientation[2] = 0.0;
    out.orientation[3] = std::sin(yaw / 2.0);
    constexpr int idx[3] = {0, 1, 5};  // x, y, yaw in the 6x6 layout
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out.cov[idx[i] * 6 + idx[j]] = r.covariance(i, j);
  } else {
    for (int i = 0; i < 3; ++i) out.translation[i] = r.delta.translation()[i];
    const Eigen::Quaterniond q(Eigen::Matrix3d(r.delta.linear()));
    const Eigen::Quaterniond qn = q.normalized();
    out.orientation[0] = qn.w();
    out.orientation[1] = qn.x();
    out.orientation[2] = qn.y();
    out.orientation[3] = qn.z();
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) out.cov[i * 6 + j] = r.covariance(i, j);
  }
  const bool icp = source == Msg::SOURCE_ICP;
  out.source = source;
  out.degenerate = r.degenerate;
  out.iterations = icp ? r.iterations : 0;
  out.points = static_cast<std::int32_t>(r.scan_points);
  out.inlier_ratio = static_cast<float>(r.inlier_ratio);
  out.rmse = icp ? result_rmse(r) : 0.0f;
}

void fill_pose2d(const Eigen::Isometry2d& t, std::int64_t utime, sextant::pose2d_t& out) {
  out.utime = utime;
  out.x = t.translation().x();
  out.y = t.translation().y();
  out.theta = std::atan2(t.linear()(1, 0), t.linear()(0, 0));
}

void fill_pose3d(const Eigen::Isometry3d& t, std::int64_t utime, sextant::pose3d_t& out) {
  out.utime = utime;
  for (int i = 0; i < 3; ++i) out.position[i] = t.translation()[i];
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::Matrix3d(t.linear())).normalized();
  out.orientation[0] = q.w();
  out.orientation[1] = q.x();
  out.orientation[2] = q.y();
  out.orientation[3] = q.z();
}

namespace {
// Ad(T^-1) for T = (R, t): the right increment of X moved to the right of X * T.
Eigen::Matrix3d adjoint_of_inverse(const Eigen::Isometry2d& t) noexcept {
  const Eigen::Matrix2d rt = t.linear().transpose();
  const Eigen::Vector2d jt(-t.translation().y(), t.translation().x());
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  a.topLeftCorner<2, 2>() = rt;
  a.topRightCorner<2, 1>() = rt * jt;
  a(2, 2) = 1.0;
  return a;
}
}  // namespace

void PoseCovariance2::add(const Eigen::Isometry2d& delta, const Eigen::Matrix3d& cov) noexcept {
  const Eigen::Matrix3d a = adjoint_of_inverse(delta);
  sensor_ = a * sensor_ * a.transpose() + cov;
  sensor_ = 0.5 * (sensor_ + sensor_.transpose()).eval();
}

Eigen::Matrix3d PoseCovariance2::in_frame(const Eigen::Isometry2d& frame_T_base,
                                          const Eigen::Isometry2d& sensor_T_base) const noexcept {
  Eigen::Matrix3d j = Eigen::Matrix3d::Identity();
  j.topLeftCorner<2, 2>() = frame_T_base.linear();
  const Eigen::Matrix3d m = j * adjoint_of_inverse(sensor_T_base);
  Eigen::Matrix3d c = m * sensor_ * m.transpose();
  return 0.5 * (c + c.transpose());
}

void fill_odometry2d(const Eigen::Isometry2d& frame_T_base,
                     const Eigen::Isometry2d& previous_T_base, double dt_s,
                     const Eigen::Matrix3d& cov, std::int64_t utime, sextant::odometry2d_t& out) {
  out.utime = utime;
  out.x = frame_T_base.translation().x();
  out.y = frame_T_base.translation().y();
  out.theta = std::atan2(frame_T_base.linear()(1, 0), frame_T_base.linear()(0, 0));
  out.v = 0.0;
  out.omega = 0.0;
  if (dt_s > 0.0) {
    const Eigen::Isometry2d step = previous_T_base.inverse() * frame_T_base;
    out.v = step.translation().x() / dt_s;
    out.omega = std::atan2(step.linear()(1, 0), step.linear()(0, 0)) / dt_s;
  }
  for (int i = 0; i < 9; ++i) out.cov[i] = cov(i / 3, i % 3);
}

template void fill_registration<2>(const lo::OdometryResult<2>&, std::int8_t, std::int64_t,
                                   std::int64_t, Msg&);
template void fill_registration<3>(const lo::OdometryResult<3>&, std::int8_t, std::int64_t,
                                   std::int64_t, Msg&);

}  // namespace sextant::icp_odometry
