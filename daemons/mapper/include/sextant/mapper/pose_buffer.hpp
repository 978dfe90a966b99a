#pragma once
// Time-ordered ring of planar poses; interpolates the pose at a scan's time.
// Fixed capacity (no allocation after construction). Poses must arrive in time order: an older
// or equal stamp, or a non-finite pose, is rejected and counted by the caller.
#include <cstdint>

#include "sextant/mapper/stamped_ring.hpp"

namespace sextant::mapper {

struct StampedPose2 {
  std::int64_t utime = 0;                // [us]
  double x = 0.0, y = 0.0, theta = 0.0;  // [m, m, rad]
};

class PoseBuffer {
 public:
  explicit PoseBuffer(std::size_t capacity);
  // False (pose ignored) if non-finite or not newer than the last pose.
  [[nodiscard]] bool push(const StampedPose2& p) noexcept;
  // Pose at `utime`: linear interpolation in x, y and along the shortest angle between the two
  // bracketing poses; outside the buffered span, the end pose if it is at most `max_gap_us`
  // away (kTooOld / kTooNew otherwise). Also kTooOld / kTooNew when the bracketing poses are
  // more than 2 * max_gap_us apart (a gap in the pose stream).
  [[nodiscard]] PoseLookup at(std::int64_t utime, std::int64_t max_gap_us,
                              StampedPose2& out) const noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return ring_.size(); }
  [[nodiscard]] bool empty() const noexcept { return ring_.empty(); }
  void clear() noexcept { ring_.clear(); }
  [[nodiscard]] std::int64_t newest_utime() const noexcept { return ring_.newest_utime(); }

 private:
  StampedRing<StampedPose2> ring_;
};

}  // namespace sextant::mapper
