#include "sextant/mapper/pose_buffer.hpp"

#include <cmath>
#include <numbers>

namespace sextant::mapper {

PoseBuffer::PoseBuffer(std::size_t capacity) : ring_(capacity) {}

bool PoseBuffer::push(const StampedPose2& p) noexcept {
  if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta))) return false;
  return ring_.push(p);
}

PoseLookup PoseBuffer::at(std::int64_t t, std::int64_t max_gap, StampedPose2& out) const noexcept {
  const auto br = ring_.bracket(t, max_gap);
  if (br.status != PoseLookup::kOk) return br.status;
  const StampedPose2& a = *br.a;
  if (br.b == nullptr) {  // just outside the span: the end pose
    out = a;
    out.utime = t;
    return PoseLookup::kOk;
  }
  const StampedPose2& b = *br.b;
  const double s = static_cast<double>(t - a.utime) / static_cast<double>(b.utime - a.utime);
  const double dth =
      std::remainder(b.theta - a.theta, 2.0 * std::numbers::pi);  // shortest way round
  out.utime = t;
  out.x = a.x + s * (b.x - a.x);
  out.y = a.y + s * (b.y - a.y);
  out.theta = std::remainder(a.theta + s * dth, 2.0 * std::numbers::pi);
  return PoseLookup::kOk;
}

}  // namespace sextant::mapper
