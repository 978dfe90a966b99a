#include "sextant/mapper/pose_buffer3.hpp"

#include <cmath>

namespace sextant::mapper {

PoseBuffer3::PoseBuffer3(std::size_t capacity) : ring_(capacity < 2 ? 2 : capacity) {}

std::int64_t PoseBuffer3::newest_utime() const noexcept {
  return size_ == 0 ? INT64_MIN : get(size_ - 1).utime;
}

bool PoseBuffer3::push(const StampedPose3& p) noexcept {
  if (!p.position.allFinite() || !p.orientation.coeffs().allFinite()) return false;
  if (std::abs(p.orientation.norm() - 1.0) > 1e-3) return false;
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

PoseLookup PoseBuffer3::at(std::int64_t t, std::int64_t max_gap, StampedPose3& out) const noexcept {
  if (size_ == 0) return PoseLookup::kEmpty;
  const StampedPose3& first = get(0);
  const StampedPose3& last = get(size_ - 1);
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
  std::size_t lo = 0, hi = size_ - 1;  // bracketing pair by binary search (ring is time-ordered)
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (get(mid).utime <= t) lo = mid; else hi = mid;
  }
  const StampedPose3& a = get(lo);
  const StampedPose3& b = get(hi);
  if (a.utime == t) {  // exact stamp: bit-identical pose (the lockstep/oracle tests rely on it)
    out = a;
    return PoseLookup::kOk;
  }
  if (b.utime - a.utime > 2 * max_gap) return PoseLookup::kTooOld;
  const double s = static_cast<double>(t - a.utime) / static_cast<double>(b.utime - a.utime);
  out.utime = t;
  out.position = a.position + s * (b.position - a.position);
  out.orientation = a.orientation.slerp(s, b.orientation).normalized();
  return PoseLookup::kOk;
}

}  // namespace sextant::mapper
