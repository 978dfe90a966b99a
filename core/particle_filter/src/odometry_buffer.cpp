#include "sextant/particle_filter/odometry_buffer.hpp"

namespace sextant::particle_filter {

OdometryBuffer::OdometryBuffer(std::size_t capacity)
    : utimes_(capacity == 0 ? 1 : capacity), poses_(capacity == 0 ? 1 : capacity) {}

void OdometryBuffer::push(std::int64_t utime, const Pose2& pose) noexcept {
  if (count_ == utimes_.size()) {
    head_ = (head_ + 1) % utimes_.size();
    --count_;
  }
  const std::size_t s = slot(count_);
  utimes_[s] = utime;
  poses_[s] = pose;
  ++count_;
}

std::int64_t OdometryBuffer::newest_utime() const noexcept {
  return count_ ? utimes_[slot(count_ - 1)] : 0;
}
std::int64_t OdometryBuffer::oldest_utime() const noexcept { return count_ ? utimes_[slot(0)] : 0; }

std::optional<Pose2> OdometryBuffer::at(std::int64_t utime,
                                        std::int64_t max_hold_us) const noexcept {
  if (count_ == 0) return std::nullopt;
  const std::size_t newest = slot(count_ - 1);
  if (utime >= utimes_[newest]) {
    if (utime - utimes_[newest] <= max_hold_us) return poses_[newest];
    return std::nullopt;
  }
  if (utime < utimes_[slot(0)]) return std::nullopt;
  // Newest first: scans usually ask about the recent past.
  for (std::size_t k = count_ - 1; k > 0; --k) {
    const std::size_t a = slot(k - 1), b = slot(k);
    if (utimes_[a] <= utime && utime < utimes_[b]) {
      const double f =
          static_cast<double>(utime - utimes_[a]) / static_cast<double>(utimes_[b] - utimes_[a]);
      const Pose2& p = poses_[a];
      const Pose2& q = poses_[b];
      return Pose2{p.x + f * (q.x - p.x), p.y + f * (q.y - p.y),
                   wrap_angle(p.theta + f * wrap_angle(q.theta - p.theta))};
    }
  }
  return poses_[slot(0)];
}

}  // namespace sextant::particle_filter
