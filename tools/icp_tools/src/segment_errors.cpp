#include "segment_errors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace sextant::icp_tools {

namespace {

double angle_of(const Eigen::Isometry2d& e) {
  return std::abs(std::atan2(e.linear()(1, 0), e.linear()(0, 0)));
}
double angle_of(const Eigen::Isometry3d& e) {
  // theta = acos((trace R - 1) / 2), clamped against rounding.
  return std::acos(std::clamp((e.linear().trace() - 1.0) / 2.0, -1.0, 1.0));
}

template <typename Iso>
SegmentErrors segment_errors_impl(std::span<const Iso> reference, std::span<const Iso> estimate,
                                  double length) {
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
    const Iso g = reference[i].inverse() * reference[j];
    const Iso p = estimate[i].inverse() * estimate[j];
    const Iso e = g.inverse() * p;
    const double t = e.translation().norm();
    const double h = angle_of(e);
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

}  // namespace

SegmentErrors segment_errors(std::span<const Eigen::Isometry2d> reference,
                             std::span<const Eigen::Isometry2d> estimate, double length) {
  return segment_errors_impl<Eigen::Isometry2d>(reference, estimate, length);
}

SegmentErrors segment_errors(std::span<const Eigen::Isometry3d> reference,
                             std::span<const Eigen::Isometry3d> estimate, double length) {
  return segment_errors_impl<Eigen::Isometry3d>(reference, estimate, length);
}

std::string parse_segment_lengths(const std::string& text, std::vector<double>& lengths) {
  lengths.clear();
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = text.find(',', pos);
    const std::string item =
        text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0.0))
      return "'" + item + "' is not a positive number";
    lengths.push_back(v);
    if (comma == std::string::npos) return "";
    pos = comma + 1;
  }
}

}  // namespace sextant::icp_tools
