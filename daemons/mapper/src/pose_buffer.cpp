#include "sextant/mapper/pose_buffer.hpp"

#include <cmath>
#include <numbers>

namespace sextant::mapper {

PoseBuffer::PoseBuffer(std::size_t capacity) : ring_(capacity < 2 ? 2 : capacity) {}

std::int64_t PoseBuffer::newest_utime() const noexcept {
  return size_ == 0 ? INT64_MIN : get(size_ - 1).utime;
}

bool PoseBuffer::push(const StampedPose2& p) noexcept {
  if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta))) return false;
  if (size_ > 0 && p.utime <= get(size_ - 1).utime) return false;
  if (size_ < ring_.size()) {
    ring_[(head_ + size_) % ring_.size()] = p;
    ++size_;
  } else {
    ring_[head_] = p;
    head_ = (head_ + 1) % ring_.size();
  }
  return true;
}

PoseLookup PoseBuffer::at(std::int64_t t, std::int64_t max_gap, StampedPose2& out) const noexcept {
  if (size_ == 0) return PoseLookup::kEmpty;
  const StampedPose2& first = get(0);
  const StampedPose2& last = get(size_ - 1);
  if (t <= first.utime) {
    if (first.utime - t > max_gap) return PoseLookup::kTooOld;
    out = first;
    out.utime = t;
    return PoseLookup::kOk;
  }
  if (t >= last.utime) {
    if (t - last.utime > max_gap) return PoseLookup::kTooNew;
    out = last;
    out.utime = t;
    return PoseLookup::kOk;
  }
  // Binary search for the bracketing pair (ring indices are time-ordered).
  std::size_t lo = 0, hi = size_ - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (get(mid).utime <= t) lo = mid; else hi = mid;
  }
  const StampedPose2& a = get(lo);
  const StampedPose2& b = get(hi);
  if (b.utime - a.utime > 2 * max_gap) return PoseLookup::kTooOld;
  const double s = static_cast<double>(t - a.utime) / static_cast<double>(b.utime - a.utime);
  double dth = b.theta - a.theta;
  dth = std::remainder(dth, 2.0 * std::numbers::pi);  // shortest way round
  out.utime = t;
  out.x = a.x + s * (b.x - a.x);
  out.y = a.y + s * (b.y - a.y);
  out.theta = std::remainder(a.theta + s * dth, 2.0 * std::numbers::pi);
  return PoseLookup::kOk;
}

}  // namespace sextant::mapper
