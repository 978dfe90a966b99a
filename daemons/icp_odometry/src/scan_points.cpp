#include "sextant/icp_odometry/scan_points.hpp"

#include <algorithm>
#include <cmath>

namespace sextant::icp_odometry {

namespace {

bool beam_usable(float r, float range_min, float range_max) {
  return std::isfinite(r) && r >= range_min && r > 0.0f && r < range_max;
}

// Two passes: count the usable items, then keep every stride-th so that at most cap remain.
template <class Usable, class Emit>
ConversionCounts decimate(std::size_t n, std::size_t cap, Usable usable, Emit emit,
                          ConversionCounts c) {
  std::size_t n_usable = 0;
  for (std::size_t i = 0; i < n; ++i) n_usable += usable(i) ? 1 : 0;
  const std::size_t stride = cap == 0 ? 1 : (n_usable > cap ? (n_usable + cap - 1) / cap : 1);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n && cap > 0; ++i) {
    if (!usable(i)) continue;
    if (k++ % stride == 0 && c.points < cap) emit(i, c.points++);
  }
  c.decimated = n_usable - c.points;
  return c;
}

}  // namespace

bool laser_scan_header_ok(const sextant::laser_scan_t& s) {
  return std::isfinite(s.angle_min) && std::isfinite(s.angle_increment) &&
         s.angle_increment != 0.0f && std::isfinite(s.range_min) && s.range_min >= 0.0f &&
         !std::isnan(s.range_max) && s.range_max > s.range_min && s.nranges >= 0 &&
         static_cast<std::size_t>(s.nranges) <= s.ranges.size();
}

ConversionCounts laser_scan_to_points(const sextant::laser_scan_t& s,
                                      std::span<Eigen::Vector2d> out) {
  ConversionCounts c;
  // nranges, not ranges.size(): LCM 1.3's decode() skips the resize for a zero count, so a
  // reused message keeps the previous scan's ranges after an empty one.
  const std::size_t n = static_cast<std::size_t>(s.nranges);
  for (std::size_t i = 0; i < n; ++i) {
    const float r = s.ranges[i];
    if (beam_usable(r, s.range_min, s.range_max)) continue;
    if (std::isfinite(r) && r >= s.range_max)
      ++c.max_range;
    else if (!(std::isinf(r) && r > 0.0f && std::isinf(s.range_max)))
      ++c.invalid;
    else
      ++c.max_range;  // +Inf with an unbounded sensor: no return
  }
  return decimate(
      n, out.size(),
      [&](std::size_t i) { return beam_usable(s.ranges[i], s.range_min, s.range_max); },
      [&](std::size_t i, std::size_t k) {
        const double a = static_cast<double>(s.angle_min) +
                         static_cast<double>(i) * static_cast<double>(s.angle_increment);
        const double r = s.ranges[i];
        out[k] = Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
      },
      c);
}

ConversionCounts point_cloud_to_points(const sextant::point_cloud_t& cloud,
                                       std::span<Eigen::Vector3d> out) {
  ConversionCounts c;
  auto finite = [&](std::size_t i) {
    const auto& p = cloud.points[i];
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
  };
  // npoints, not points.size() (see above).
  const std::size_t n = static_cast<std::size_t>(std::max(
      0, std::min<std::int32_t>(cloud.npoints, static_cast<std::int32_t>(cloud.points.size()))));
  for (std::size_t i = 0; i < n; ++i) c.invalid += finite(i) ? 0 : 1;
  return decimate(
      n, out.size(), finite,
      [&](std::size_t i, std::size_t k) {
        const auto& p = cloud.points[i];
        out[k] = Eigen::Vector3d(p[0], p[1], p[2]);
      },
      c);
}

}  // namespace sextant::icp_odometry
