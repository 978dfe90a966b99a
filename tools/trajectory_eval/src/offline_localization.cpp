#include "sextant/trajectory_eval/offline_localization.hpp"

#include <ctime>

namespace sextant::trajectory_eval {
namespace {
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

std::vector<OfflineStep> run_offline(const RadishRun& run, const particle_filter::GridView& map,
                                     const OfflineOptions& o, particle_filter::Stats* stats) {
  particle_filter::ParticleFilterConfig cfg = o.filter;
  cfg.laser_pose = {run.laser_offset_x, 0.0, 0.0};
  particle_filter::ParticleFilter f(cfg, map);
  if (o.global_init) {
    f.init_global();
  } else {
    f.init_gaussian(o.init_pose, o.init_cov);
  }
  std::vector<OfflineStep> steps;
  const auto& scans = run.raw.front_scans;
  const std::int64_t start_utime = scans.at(o.start_scan).stamp.utime;
  std::size_t updates = 0;
  bool cut_done = false;
  std::int64_t resume_utime = 0;
  for (const LogEvent& ev : run.events) {
    if (ev.utime < start_utime - 1'000'000) continue;  // keep 1 s of odometry before the start
    if (cut_done && ev.utime < resume_utime) continue;
    if (!ev.is_scan) {
      if (!o.flaser_odometry) {
        const auto& od = run.raw.odometry[ev.index];
        f.add_odometry(ev.utime, {od.pose.x, od.pose.y, od.pose.theta});
      }
      continue;
    }
    if (ev.index < o.start_scan) continue;
    const auto& s = scans[ev.index];
    if (o.flaser_odometry)
      f.add_odometry(ev.utime, {s.robot_pose.x, s.robot_pose.y, s.robot_pose.theta});
    const std::int64_t taken = ev.utime - o.scan_latency_us;
    const particle_filter::ScanView view{
        taken, static_cast<float>(s.angle_min), static_cast<float>(s.angle_increment),
        0.0f,  static_cast<float>(s.max_range), s.ranges};
    const double t0 = thread_cpu_seconds();
    const particle_filter::UpdateResult r = f.update(view);
    const double t1 = thread_cpu_seconds();
    if (r == particle_filter::UpdateResult::kUpdated) ++updates;
    OfflineStep st;
    st.scan = ev.index;
    st.utime = ev.utime;
    st.pose = f.pose_at(taken);
    st.updated = r == particle_filter::UpdateResult::kUpdated;
    st.localized = f.estimate().localized;
    st.modes = f.estimate().modes;
    st.second_mode_weight = f.estimate().top_modes[1].weight;
    st.inlier_fraction = f.estimate().inlier_fraction;
    st.w_fast = f.w_fast();
    st.w_slow = f.w_slow();
    st.sensor_resets = f.stats().global_candidate_searches;
    st.particles = f.particle_count();
    st.updates = updates;
    st.after_cut = cut_done;
    st.cpu_seconds = t1 - t0;
    steps.push_back(st);
    if (o.max_updates > 0 && updates >= o.max_updates) break;
    if (o.cut_at_update && !cut_done && updates >= *o.cut_at_update) {
      cut_done = true;
      resume_utime = ev.utime + static_cast<std::int64_t>(o.cut_seconds * 1e6);
      f.reset_odometry();  // no odometry across the cut: the increment over it is zero
    }
  }
  if (stats != nullptr) *stats = f.stats();
  return steps;
}

}  // namespace sextant::trajectory_eval
