#pragma once
// A fixed-capacity ring of timestamped odometry poses, interpolated to scan times (odometry
// and scans arrive at different rates). Never allocates after construction.
#include <cstdint>
#include <optional>
#include <vector>

#include "sextant/particle_filter/pose2.hpp"

namespace sextant::particle_filter {

class OdometryBuffer {
 public:
  explicit OdometryBuffer(std::size_t capacity);

  // Appends; the caller guarantees utime > newest_utime() and a finite pose. Overwrites the oldest.
  void push(std::int64_t utime, const Pose2& pose) noexcept;
  [[nodiscard]] bool empty() const noexcept { return count_ == 0; }
  [[nodiscard]] std::int64_t newest_utime() const noexcept;
  [[nodiscard]] std::int64_t oldest_utime() const noexcept;
  void clear() noexcept { count_ = 0; }

  // Pose at `utime`: linear interpolation between the bracketing entries (heading along the
  // shorter arc); the newest pose when utime is after it by at most max_hold_us; nullopt when
  // utime is before the oldest entry or too far after the newest.
  [[nodiscard]] std::optional<Pose2> at(std::int64_t utime,
                                        std::int64_t max_hold_us) const noexcept;

 private:
  [[nodiscard]] std::size_t slot(std::size_t i) const noexcept {
    return (head_ + i) % utimes_.size();
  }
  std::vector<std::int64_t> utimes_;
  std::vector<Pose2> poses_;
  std::size_t head_ = 0;  // oldest
  std::size_t count_ = 0;
};

}  // namespace sextant::particle_filter
