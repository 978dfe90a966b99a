// Two-stage linear least squares (wheel_calibration.hpp).
#include "sextant/odometry_calibration/wheel_calibration.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace sextant::odometry_calibration {
namespace {

struct Segment {
  std::size_t begin = 0, end = 0;  // sample indices, end inclusive
};

// Reference displacement of `b` in the frame of `a`, and the heading change.
Eigen::Vector3d relative(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::cos(a.z()), s = std::sin(a.z());
  const double dx = b.x() - a.x(), dy = b.y() - a.y();
  return {c * dx + s * dy, -s * dx + c * dy, std::remainder(b.z() - a.z(), 2 * std::numbers::pi)};
}

// Solves the 2-parameter normal equations; covariance s^2 (A^T A)^-1. False if singular.
bool solve2(const Eigen::MatrixX2d& a, const Eigen::VectorXd& y, Eigen::Vector2d& x,
            Eigen::Matrix2d& cov, double& rms) {
  const Eigen::Matrix2d ata = a.transpose() * a;
  if (!(std::abs(ata.determinant()) > 1e-12 * ata.squaredNorm())) return false;
  const Eigen::Matrix2d inv = ata.inverse();
  x = inv * (a.transpose() * y);
  const Eigen::VectorXd r = y - a * x;
  const double dof = static_cast<double>(a.rows()) - 2.0;
  const double s2 = dof > 0 ? r.squaredNorm() / dof : 0.0;
  cov = s2 * inv;
  rms = std::sqrt(r.squaredNorm() / static_cast<double>(a.rows()));
  return x.allFinite();
}

}  // namespace

std::string calibrate(const std::vector<CalibrationSample>& samples, const CalibrationOptions& opt,
                      CalibrationResult& out) {
  out = CalibrationResult{};
  if (!(std::isfinite(opt.ticks_per_revolution) && opt.ticks_per_revolution > 0))
    return "ticks_per_revolution must be finite and > 0";
  if (!(std::isfinite(opt.segment_seconds) && opt.segment_seconds > 0))
    return "segment_seconds must be finite and > 0";
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    if (!std::isfinite(s.left) || !std::isfinite(s.right) || !s.reference.allFinite())
      return "sample " + std::to_string(i) + ": non-finite counts or reference";
    if (i > 0 && s.utime <= samples[i - 1].utime)
      return "sample " + std::to_string(i) + ": time not increasing";
  }
  const double rad_per_count = 2.0 * std::numbers::pi / opt.ticks_per_revolution;
  const auto seg_us = static_cast<std::int64_t>(std::llround(opt.segment_seconds * 1e6));

  std::vector<Segment> segments;
  for (std::size_t b = 0; b + 1 < samples.size();) {
    std::size_t e = b + 1;
    while (e + 1 < samples.size() && samples[e].utime - samples[b].utime < seg_us) ++e;
    const Eigen::Vector3d rel = relative(samples[b].reference, samples[e].reference);
    if (rel.head<2>().norm() >= opt.min_segment_distance ||
        std::abs(rel.z()) >= opt.min_segment_rotation)
      segments.push_back({b, e});
    b = e;
  }
  if (segments.size() < 3) return "fewer than 3 segments with motion";

  // Stage 1: heading.
  const auto n = static_cast<Eigen::Index>(segments.size());
  Eigen::MatrixX2d a1(n, 2);
  Eigen::VectorXd y1(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Segment& g = segments[static_cast<std::size_t>(i)];
    a1(i, 0) = rad_per_count * (samples[g.end].right - samples[g.begin].right);
    a1(i, 1) = -rad_per_count * (samples[g.end].left - samples[g.begin].left);
    y1(i) = relative(samples[g.begin].reference, samples[g.end].reference).z();
  }
  Eigen::Vector2d k;
  Eigen::Matrix2d cov_k;
  if (!solve2(a1, y1, k, cov_k, out.heading_rms))
    return "heading equations singular: the data needs turns and straight driving";
  if (!(k(0) > 0 && k(1) > 0))
    return "heading fit gives non-positive radius/track ratios (left/right swapped or the "
           "reference's heading sign reversed?)";

  // Stage 2: the scale b from the displacements, two rows per segment (r = k b).
  Eigen::VectorXd a2(2 * n), y2(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Segment& g = segments[static_cast<std::size_t>(i)];
    double th = 0.0, ax = 0.0, ay = 0.0;
    for (std::size_t j = g.begin; j < g.end; ++j) {
      const double pr = rad_per_count * (samples[j + 1].right - samples[j].right);
      const double pl = rad_per_count * (samples[j + 1].left - samples[j].left);
      const double dth = k(0) * pr - k(1) * pl;
      const double h = 0.5 * dth;
      const double sinc = std::abs(h) < 1e-6 ? 1.0 - h * h / 6.0 : std::sin(h) / h;
      const double ds_per_b = 0.5 * (k(0) * pr + k(1) * pl);
      ax += ds_per_b * sinc * std::cos(th + h);
      ay += ds_per_b * sinc * std::sin(th + h);
      th += dth;
    }
    const Eigen::Vector3d rel = relative(samples[g.begin].reference, samples[g.end].reference);
    a2(2 * i) = ax;
    a2(2 * i + 1) = ay;
    y2(2 * i) = rel.x();
    y2(2 * i + 1) = rel.y();
  }
  const double ata = a2.squaredNorm();
  if (!(ata > 1e-12)) return "displacement equations singular: the data needs driving";
  const double b = a2.dot(y2) / ata;
  const Eigen::VectorXd res2 = y2 - b * a2;
  const double var_b = res2.squaredNorm() / std::max<double>(1.0, 2.0 * n - 1.0) / ata;
  out.position_rms = std::sqrt(res2.squaredNorm() / static_cast<double>(2 * n));
  if (!(std::isfinite(b) && b > 0)) return "displacement fit gives a non-positive track width";

  out.track_width = b;
  out.track_width_sigma = std::sqrt(var_b);
  out.right_wheel_radius = k(0) * b;
  out.left_wheel_radius = k(1) * b;
  // r = k b to first order, stages independent: var(r) = b^2 var(k) + k^2 var(b).
  out.right_wheel_radius_sigma = std::sqrt(b * b * cov_k(0, 0) + k(0) * k(0) * var_b);
  out.left_wheel_radius_sigma = std::sqrt(b * b * cov_k(1, 1) + k(1) * k(1) * var_b);
  out.segments = static_cast<int>(n);
  return "";
}

}  // namespace sextant::odometry_calibration
