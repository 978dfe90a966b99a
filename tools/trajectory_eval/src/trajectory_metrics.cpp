#include "sextant/trajectory_eval/trajectory_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace sextant::trajectory_eval {
namespace {
double wrap(double a) {
  constexpr double kPi = 3.14159265358979323846;
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}
// a^-1 (+) b
StampedPose between(const StampedPose& a, const StampedPose& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  const double dx = b.x - a.x, dy = b.y - a.y;
  return {b.utime, c * dx + s * dy, -s * dx + c * dy, wrap(b.theta - a.theta)};
}
}  // namespace

ErrorStats error_stats(std::vector<double> v) {
  ErrorStats s;
  s.count = v.size();
  if (v.empty()) return s;
  double sum = 0.0, sum2 = 0.0;
  for (double e : v) {
    sum += e;
    sum2 += e * e;
    s.max = std::max(s.max, e);
  }
  s.mean = sum / static_cast<double>(v.size());
  s.rmse = std::sqrt(sum2 / static_cast<double>(v.size()));
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  s.median = v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
  return s;
}

TrajectoryErrors compare_trajectories(const Trajectory& est, const Trajectory& ref,
                                      std::size_t delta) {
  TrajectoryErrors r;
  const std::size_t n = std::min(est.size(), ref.size());
  std::vector<double> at, ah, rt, rh;
  for (std::size_t k = 0; k < n; ++k) {
    at.push_back(std::hypot(est[k].x - ref[k].x, est[k].y - ref[k].y));
    ah.push_back(std::abs(wrap(est[k].theta - ref[k].theta)));
  }
  if (delta >= 1) {
    for (std::size_t k = 0; k + delta < n; ++k) {
      const StampedPose q = between(ref[k], ref[k + delta]);
      const StampedPose p = between(est[k], est[k + delta]);
      const StampedPose e = between(q, p);
      rt.push_back(std::hypot(e.x, e.y));
      rh.push_back(std::abs(e.theta));
    }
  }
  r.ate_translation = error_stats(std::move(at));
  r.ate_heading = error_stats(std::move(ah));
  r.rpe_translation = error_stats(std::move(rt));
  r.rpe_heading = error_stats(std::move(rh));
  return r;
}

void associate_by_time(const Trajectory& est, const Trajectory& ref, std::int64_t max_dt_us,
                       Trajectory& est_out, Trajectory& ref_out) {
  est_out.clear();
  ref_out.clear();
  if (est.empty()) return;
  Trajectory sorted = est;
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.utime < b.utime; });
  for (const StampedPose& r : ref) {
    auto it = std::lower_bound(sorted.begin(), sorted.end(), r.utime,
                               [](const StampedPose& p, std::int64_t t) { return p.utime < t; });
    const StampedPose* best = nullptr;
    if (it != sorted.end()) best = &*it;
    if (it != sorted.begin() &&
        (best == nullptr || r.utime - (it - 1)->utime < best->utime - r.utime))
      best = &*(it - 1);
    if (best != nullptr && std::llabs(best->utime - r.utime) <= max_dt_us) {
      est_out.push_back(*best);
      ref_out.push_back(r);
    }
  }
}

}  // namespace sextant::trajectory_eval
