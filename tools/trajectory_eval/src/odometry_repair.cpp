#include "sextant/trajectory_eval/odometry_repair.hpp"

#include <algorithm>
#include <vector>

#include "sextant/particle_filter/pose2.hpp"

namespace sextant::trajectory_eval {
namespace {
using particle_filter::Pose2;
Pose2 to_pose(const datasets::Pose2& p) { return {p.x, p.y, p.theta}; }
datasets::Pose2 from_pose(const Pose2& p) {
  datasets::Pose2 q = {};
  q.x = p.x;
  q.y = p.y;
  q.theta = p.theta;
  return q;
}
// The increment `d` (in the previous pose's frame) integrated with the signed velocity `tv`.
bool mirror_if_contradicting(Pose2& d, double tv) {
  if (!(tv < 0.0) || !(d.x > 0.0)) return false;
  d.x = -d.x;
  d.y = -d.y;
  return true;
}
}  // namespace

OdometryRepairStats repair_reverse_odometry(datasets::CarmenLog& log) {
  OdometryRepairStats st;
  auto& od = log.odometry;
  if (od.empty()) return st;
  // Raw poses kept for the FLASER residuals.
  std::vector<Pose2> raw(od.size());
  for (std::size_t k = 0; k < od.size(); ++k) raw[k] = to_pose(od[k].pose);
  Pose2 repaired = raw[0];
  std::vector<Pose2> fixed(od.size());
  fixed[0] = repaired;
  // Until the first mirrored increment the poses are kept as logged (bit-identical).
  std::vector<bool> untouched(od.size(), true);
  for (std::size_t k = 1; k < od.size(); ++k) {
    Pose2 d = particle_filter::between(raw[k - 1], raw[k]);
    if (mirror_if_contradicting(d, 0.5 * (od[k - 1].tv + od[k].tv))) ++st.odom_mirrored;
    if (st.odom_mirrored == 0) {
      repaired = raw[k];
    } else {
      repaired = particle_filter::compose(repaired, d);
      untouched[k] = false;
    }
    fixed[k] = repaired;
  }
  if (st.odom_mirrored == 0) return st;  // nothing contradicts: leave the log bit-identical
  for (std::size_t k = 0; k < od.size(); ++k) od[k].pose = from_pose(fixed[k]);
  // FLASER: residual from the last ODOM record at or before the scan's time.
  for (auto& s : log.front_scans) {
    const auto it = std::upper_bound(
        od.begin(), od.end(), s.stamp.utime,
        [](std::int64_t t, const datasets::OdometryRecord& r) { return t < r.stamp.utime; });
    if (it == od.begin()) continue;  // before the first ODOM: nothing to anchor on
    const auto k = static_cast<std::size_t>(it - od.begin()) - 1;
    Pose2 d = particle_filter::between(raw[k], to_pose(s.robot_pose));
    const double tv = k + 1 < od.size() ? 0.5 * (od[k].tv + od[k + 1].tv) : od[k].tv;
    const bool mirrored = mirror_if_contradicting(d, tv);
    if (mirrored) ++st.scans_mirrored;
    if (!mirrored && untouched[k]) continue;  // as logged
    s.robot_pose = from_pose(particle_filter::compose(fixed[k], d));
  }
  return st;
}

}  // namespace sextant::trajectory_eval
