#pragma once
// Time-ordered ring of 3D poses (sextant::pose3d_t on the 3D pose channel); gives the pose at a
// point cloud's time. Same rules as PoseBuffer (pose_buffer.hpp): fixed capacity, poses must
// arrive in time order, a non-finite pose or a quaternion whose norm is not 1 +- 1e-3 is
// rejected, lookups outside the buffered span or across a gap > 2 * max_gap fail.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "sextant/mapper/stamped_ring.hpp"

namespace sextant::mapper {

struct StampedPose3 {
  std::int64_t utime = 0;                                           // [us]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // [m] in the map frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // child -> map, unit
};

class PoseBuffer3 {
 public:
  explicit PoseBuffer3(std::size_t capacity);
  // False (pose ignored) if non-finite, not a unit quaternion, or not newer than the last pose.
  [[nodiscard]] bool push(const StampedPose3& p) noexcept;
  // Pose at `utime`: an exact stamp returns that pose unchanged; between two poses, linear
  // interpolation of the position and slerp of the orientation (Shoemake 1985) at
  // s = (t - t_a) / (t_b - t_a); outside the span, the end pose if within `max_gap_us`.
  [[nodiscard]] PoseLookup at(std::int64_t utime, std::int64_t max_gap_us,
                              StampedPose3& out) const noexcept;
  [[nodiscard]] bool empty() const noexcept { return ring_.empty(); }
  void clear() noexcept { ring_.clear(); }
  [[nodiscard]] std::size_t size() const noexcept { return ring_.size(); }
  [[nodiscard]] std::int64_t newest_utime() const noexcept { return ring_.newest_utime(); }

 private:
  StampedRing<StampedPose3> ring_;
};

}  // namespace sextant::mapper
