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

template void fill_registration<2>(const lo::OdometryResult<2>&, std::int8_t, std::int64_t, std::int64_t, Msg&);
template void fill_registration<3>(const lo::OdometryResult<3>&, std::int8_t, std::int64_t, std::int64_t, Msg&);

}  // namespace sextant::icp_odometry
