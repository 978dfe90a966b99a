#include "sextant/icp_odometry/odometry_buffer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sextant::icp_odometry {

OdometryBuffer::OdometryBuffer(std::size_t capacity, std::int64_t min_baseline)
    : ring_(std::max<std::size_t>(capacity, 2)),
      min_baseline_(std::max<std::int64_t>(min_baseline, 0)) {}

std::int64_t OdometryBuffer::newest_utime() const noexcept {
  return size_ == 0 ? 0 : ring_[(head_ + size_ - 1) % ring_.size()].utime;
}

bool OdometryBuffer::push(const StampedPose2& s) {
  if (!std::isfinite(s.x) || !std::isfinite(s.y) || !std::isfinite(s.theta)) return false;
  if (size_ > 0 && s.utime <= newest_utime()) return false;
  if (size_ == ring_.size()) {
    head_ = (head_ + 1) % ring_.size();
    --size_;
  }
  ring_[(head_ + size_) % ring_.size()] = s;
  ++size_;
  return true;
}

StampedPose2 blend(const StampedPose2& a, const StampedPose2& b, std::int64_t utime) {
  const double s = static_cast<double>(utime - a.utime) / static_cast<double>(b.utime - a.utime);
  // Heading difference wrapped to (-pi, pi]: the shorter arc.
  const double d = std::remainder(b.theta - a.theta, 2.0 * std::numbers::pi);
  StampedPose2 out;
  out.utime = utime;
  out.x = a.x + s * (b.x - a.x);
  out.y = a.y + s * (b.y - a.y);
  out.theta = std::remainder(a.theta + s * d, 2.0 * std::numbers::pi);
  return out;
}

OdometryLookup OdometryBuffer::at(std::int64_t utime, std::int64_t max_extrapolation,
                                  StampedPose2& out) const {
  if (size_ == 0) return OdometryLookup::kEmpty;
  const StampedPose2& newest = get(size_ - 1);
  if (utime == newest.utime) {
    out = newest;
    return OdometryLookup::kOk;
  }
  if (utime > newest.utime) {
    if (size_ < 2 || utime - newest.utime > max_extrapolation) return OdometryLookup::kTooNew;
    // Velocity over at least min_baseline: the newest sample that far back (newest first).
    for (std::size_t i = size_ - 1; i > 0; --i) {
      const StampedPose2& a = get(i - 1);
      if (newest.utime - a.utime >= min_baseline_) {
        out = blend(a, newest, utime);
        return OdometryLookup::kOk;
      }
    }
    return OdometryLookup::kTooNew;
  }
  if (utime < get(0).utime) return OdometryLookup::kTooOld;
  // Newest first: scans are usually close to the newest odometry.
  for (std::size_t i = size_ - 1; i > 0; --i) {
    const StampedPose2& a = get(i - 1);
    if (a.utime <= utime) {
      out = blend(a, get(i), utime);
      return OdometryLookup::kOk;
    }
  }
  out = get(0);  // utime == oldest
  return OdometryLookup::kOk;
}

}  // namespace sextant::icp_odometry
