#pragma once
// The time-ordered ring shared by the 2D and 3D pose buffers: fixed capacity (no allocation
// after construction), stamps strictly increasing, and the lookup of the poses that bracket a
// time. The buffers add their validity checks and their interpolation (2D: shortest angle;
// 3D: slerp).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sextant::mapper {

enum class PoseLookup : std::uint8_t { kOk, kTooOld, kTooNew, kEmpty };

// Pose: any struct with `std::int64_t utime` [us].
template <class Pose>
class StampedRing {
 public:
  explicit StampedRing(std::size_t capacity) : ring_(capacity < 2 ? 2 : capacity) {}

  // False (ignored) if not newer than the newest pose; when full, the oldest is overwritten.
  [[nodiscard]] bool push(const Pose& p) noexcept {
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

  // status kOk with b == nullptr: `t` is outside the buffered span but within `max_gap` of the
  // end pose `a`. kOk with both: a.utime <= t < b.utime. kTooOld / kTooNew: outside the span by
  // more than `max_gap`, or (kTooOld) bracketing poses more than 2 * max_gap apart.
  struct Bracket {
    PoseLookup status = PoseLookup::kEmpty;
    const Pose* a = nullptr;
    const Pose* b = nullptr;
  };
  [[nodiscard]] Bracket bracket(std::int64_t t, std::int64_t max_gap) const noexcept {
    if (size_ == 0) return {};
    const Pose& first = get(0);
    const Pose& last = get(size_ - 1);
    if (t <= first.utime) {
      if (first.utime - t > max_gap) return {PoseLookup::kTooOld};
      return {PoseLookup::kOk, &first};
    }
    if (t >= last.utime) {
      if (t - last.utime > max_gap) return {PoseLookup::kTooNew};
      return {PoseLookup::kOk, &last};
    }
    std::size_t lo = 0, hi = size_ - 1;  // binary search: ring indices are time-ordered
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      if (get(mid).utime <= t)
        lo = mid;
      else
        hi = mid;
    }
    const Pose& a = get(lo);
    const Pose& b = get(hi);
    if (b.utime - a.utime > 2 * max_gap) return {PoseLookup::kTooOld};
    return {PoseLookup::kOk, &a, &b};
  }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  void clear() noexcept { head_ = size_ = 0; }  // after a time jump: a new time base
  [[nodiscard]] std::int64_t newest_utime() const noexcept {
    return size_ == 0 ? INT64_MIN : get(size_ - 1).utime;
  }

 private:
  [[nodiscard]] const Pose& get(std::size_t i) const noexcept {  // 0 = oldest
    return ring_[(head_ + i) % ring_.size()];
  }
  std::vector<Pose> ring_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace sextant::mapper
