#include "segment_errors.hpp"

#include <cmath>
#include <vector>

namespace sextant::icp_tools {

SegmentErrors segment_errors(std::span<const Eigen::Isometry2d> reference,
                             std::span<const Eigen::Isometry2d> estimate, double length) {
  SegmentErrors out;
  const std::size_t n = std::min(reference.size(), estimate.size());
  if (n < 2) return out;
  std::vector<double> path(n, 0.0);
  for (std::size_t i = 1; i < n; ++i)
    path[i] = path[i - 1] + (reference[i].translation() - reference[i - 1].translation()).norm();
  double sum_t = 0.0, sum_h = 0.0, sum_t2 = 0.0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (j < i) j = i;
    while (j < n && path[j] - path[i] < length) ++j;  // path is non-decreasing: j only advances
    if (j >= n) break;
    const Eigen::Isometry2d g = reference[i].inverse() * reference[j];
    const Eigen::Isometry2d p = estimate[i].inverse() * estimate[j];
    const Eigen::Isometry2d e = g.inverse() * p;
    const double t = e.translation().norm();
    const double h = std::abs(std::atan2(e.linear()(1, 0), e.linear()(0, 0)));
    sum_t += t;
    sum_t2 += t * t;
    sum_h += h;
    ++out.segments;
  }
  if (out.segments > 0) {
    const auto m = static_cast<double>(out.segments);
    out.mean_translation = sum_t / m;
    out.mean_heading = sum_h / m;
    out.rms_translation = std::sqrt(sum_t2 / m);
  }
  return out;
}

}  // namespace sextant::icp_tools
