#include "sextant/mapper/pose_buffer3.hpp"

#include <cmath>

namespace sextant::mapper {

PoseBuffer3::PoseBuffer3(std::size_t capacity) : ring_(capacity) {}

bool PoseBuffer3::push(const StampedPose3& p) noexcept {
  if (!p.position.allFinite() || !p.orientation.coeffs().allFinite()) return false;
  if (std::abs(p.orientation.norm() - 1.0) > 1e-3) return false;
  return ring_.push(p);
}

PoseLookup PoseBuffer3::at(std::int64_t t, std::int64_t max_gap, StampedPose3& out) const noexcept {
  const auto br = ring_.bracket(t, max_gap);
  if (br.status != PoseLookup::kOk) return br.status;
  const StampedPose3& a = *br.a;
  if (br.b == nullptr || a.utime == t) {
    // Just outside the span: the end pose. An exact stamp: that pose bit for bit (the lockstep
    // and oracle tests rely on it).
    out = a;
    out.utime = t;
    return PoseLookup::kOk;
  }
  const StampedPose3& b = *br.b;
  const double s = static_cast<double>(t - a.utime) / static_cast<double>(b.utime - a.utime);
  out.utime = t;
  out.position = a.position + s * (b.position - a.position);
  out.orientation = a.orientation.slerp(s, b.orientation).normalized();
  return PoseLookup::kOk;
}

}  // namespace sextant::mapper
