#include "sextant/trajectory_eval/radish_log.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "sextant/datasets/scan_matching.hpp"

namespace sextant::trajectory_eval {
namespace {
Pose2 to_pose(const datasets::Pose2& p) { return {p.x, p.y, p.theta}; }

// datasets::read_carmen_log() with the front-scan / odometry file order kept, so the stamps
// can be repaired in the order they were written (both kinds interleaved).
std::string read_raw_log(const std::string& path, datasets::CarmenLog& log, bool repair_stamps,
                         datasets::StampRepairStats& stats) {
  datasets::CarmenReader reader(path);
  datasets::CarmenRecord rec;
  std::vector<std::pair<bool, std::size_t>> order;  // (is_scan, index) in file order
  datasets::NoReturnDetector no_return;
  while (reader.next(rec)) {
    if (rec.type == datasets::RecordType::kLaser) {
      no_return.add(rec.laser);
      const bool rear = rec.laser.source == datasets::LaserSource::kRear ||
                        rec.laser.source == datasets::LaserSource::kRobotLaserRear;
      if (!rear) order.emplace_back(true, log.front_scans.size());
      (rear ? log.rear_scans : log.front_scans).push_back(rec.laser);
    } else if (rec.type == datasets::RecordType::kOdometry) {
      order.emplace_back(false, log.odometry.size());
      log.odometry.push_back(rec.odometry);
    }
  }
  log.params = reader.params();
  log.stats = reader.stats();
  if (!reader.error().empty()) return reader.error().to_string();
  // The same no-return code as read_carmen_log() (and the converter) would use.
  log.no_return = no_return.detect(log.params);
  if (log.no_return.changes_records()) {
    for (auto* scans : {&log.front_scans, &log.rear_scans}) {
      for (auto& s : *scans) datasets::apply_no_return_range(log.no_return.range, s);
    }
  }
  if (!repair_stamps) return "";
  auto stamp = [&](const std::pair<bool, std::size_t>& o) -> datasets::CarmenStamp& {
    return o.first ? log.front_scans[o.second].stamp : log.odometry[o.second].stamp;
  };
  std::vector<std::int64_t> t(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) t[k] = stamp(order[k]).utime;
  stats = datasets::repair_dropped_leading_zeros(t);
  if (!stats.applied) return "";
  for (std::size_t k = 0; k < order.size(); ++k) {
    datasets::CarmenStamp& s = stamp(order[k]);
    const double shift =
        static_cast<double>(t[k] - s.utime) * 1e-6;  // the logger stamp shares the defect
    s.utime = t[k];
    s.ipc_timestamp += shift;
    s.logger_timestamp += shift;
  }
  return "";
}
}  // namespace

std::string load_radish_run(const std::string& raw_path, const std::string& corrected_path,
                            RadishRun& out, bool repair_odometry, bool repair_stamps) {
  out = RadishRun{};
  if (std::string e = read_raw_log(raw_path, out.raw, repair_stamps, out.stamps); !e.empty())
    return e;
  if (std::string e = datasets::read_carmen_log(corrected_path, out.corrected); !e.empty())
    return e;
  if (out.raw.front_scans.empty()) return raw_path + ": no front laser scans";
  if (repair_odometry) out.repair = repair_reverse_odometry(out.raw);
  if (auto it = out.raw.params.find("robot_frontlaser_offset"); it != out.raw.params.end()) {
    try {
      out.laser_offset_x = std::stod(it->second);
    } catch (...) {
      return raw_path + ": PARAM robot_frontlaser_offset is not a number: " + it->second;
    }
  }
  for (std::size_t i = 0; i < out.raw.front_scans.size(); ++i) {
    out.events.push_back({out.raw.front_scans[i].stamp.utime, true, i});
  }
  for (std::size_t i = 0; i < out.raw.odometry.size(); ++i) {
    out.events.push_back({out.raw.odometry[i].stamp.utime, false, i});
  }
  std::stable_sort(out.events.begin(), out.events.end(),
                   [](const LogEvent& a, const LogEvent& b) { return a.utime < b.utime; });
  // Reference base pose = corrected laser pose (+) inverse laser offset (the offset is along x).
  const Pose2 laser_in_base{out.laser_offset_x, 0.0, 0.0};
  const Pose2 base_in_laser = particle_filter::between(laser_in_base, Pose2{});
  out.reference.assign(out.raw.front_scans.size(), std::nullopt);
  for (const auto& m :
       datasets::match_scans_by_ranges(out.raw.front_scans, out.corrected.front_scans)) {
    out.reference[m.raw_index] = particle_filter::compose(
        to_pose(out.corrected.front_scans[m.corrected_index].laser_pose), base_in_laser);
  }
  out.matched = static_cast<std::size_t>(std::count_if(
      out.reference.begin(), out.reference.end(), [](const auto& r) { return r.has_value(); }));
  if (out.matched == 0) return corrected_path + ": no scan matches a scan of " + raw_path;
  // Dense reference: from the nearest matched scan (by index) along the raw odometry.
  const std::size_t n = out.raw.front_scans.size();
  std::vector<std::size_t> nearest(n, 0);
  std::optional<std::size_t> prev;
  for (std::size_t i = 0; i < n; ++i) {
    if (out.reference[i]) prev = i;
    nearest[i] = prev.value_or(n);
  }
  std::optional<std::size_t> next;
  for (std::size_t i = n; i-- > 0;) {
    if (out.reference[i]) next = i;
    if (next && (nearest[i] == n || *next - i < i - nearest[i])) nearest[i] = *next;
  }
  out.dense_reference.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = nearest[i];
    const Pose2 odom_j = to_pose(out.raw.front_scans[j].robot_pose);
    const Pose2 odom_i = to_pose(out.raw.front_scans[i].robot_pose);
    out.dense_reference[i] =
        particle_filter::compose(*out.reference[j], particle_filter::between(odom_j, odom_i));
  }
  out.dense_reference_checked.assign(n, false);
  std::optional<std::size_t> before;
  for (std::size_t i = 0; i < n; ++i) {
    if (!out.reference[i]) continue;
    out.dense_reference_checked[i] = true;
    if (before) {
      const std::size_t p = *before;
      const Pose2 odom_p = to_pose(out.raw.front_scans[p].robot_pose),
                  odom_q = to_pose(out.raw.front_scans[i].robot_pose);
      for (std::size_t k = p + 1; k < i; ++k) {
        const Pose2 odom_k = to_pose(out.raw.front_scans[k].robot_pose);
        const Pose2 fwd =
            particle_filter::compose(*out.reference[p], particle_filter::between(odom_p, odom_k));
        const Pose2 bwd =
            particle_filter::compose(*out.reference[i], particle_filter::between(odom_q, odom_k));
        out.dense_reference_checked[k] =
            std::hypot(fwd.x - bwd.x, fwd.y - bwd.y) <= kDenseReferenceAgreementXy &&
            std::abs(particle_filter::wrap_angle(fwd.theta - bwd.theta)) <=
                kDenseReferenceAgreementTheta;
      }
    }
    before = i;
  }
  return "";
}

}  // namespace sextant::trajectory_eval
