// localizer: Monte Carlo localization on a known 2D grid map (sextant::particle_filter).
// Map: a ROS map_server YAML (--map) or the mapper's MAP_GRID tiles (a complete version is
// assembled before the likelihood field is (re)built). Inputs: odometry2d_t (ODOMETRY),
// laser_scan_t (LIDAR_FRONT), pose2d_t (INITIAL_POSE). The core is driven exactly as the offline
// evaluation tool drives it (tools/trajectory_eval/src/offline_localization.cpp): odometry poses
// go into the filter's buffer, each scan calls update() (the filter interpolates the odometry at
// the scan's utime and updates only after update_min_d / update_min_a of motion), and the pose
// published for the scan is pose_at(scan.utime). With scan_wait_for_odometry a scan newer than
// the newest odometry waits (in order, up to scan_wait_max_scans) for odometry at or after its
// time: for odometry published after the scan it comes from (icp-odometry's ICP_ODOMETRY).
// Outputs: pose2d_t with covariance per used scan (POSE_ESTIMATE), the map -> odom correction
// with each estimate (MAP_TO_ODOM), a subsampled
// particle_set_t every particles_period (PARTICLES), status (RUNNING when localized, DEGRADED
// when not). Any pose2d_t on GLOBAL_LOCALIZATION re-initialises the filter globally.
// Bad input is dropped and counted: non-finite or implausible odometry (odometry_gate.hpp; a
// jump that persists re-bases the odometry), scans with unusable geometry, and an estimate that
// is not finite is never published.
#include <array>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>
#include <memory>
#include <sextant/laser_scan_t.hpp>
#include <sextant/occupancy_grid_t.hpp>
#include <sextant/odometry2d_t.hpp>
#include <sextant/particle_set_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/runtime/daemon.hpp>
#include <string>
#include <vector>

#include "sextant/io/ros_map.hpp"
#include "sextant/localizer/localizer_config.hpp"
#include "sextant/localizer/message_conversion.hpp"
#include "sextant/localizer/tile_assembler.hpp"
#include "sextant/particle_filter/odometry_buffer.hpp"

namespace pf = sextant::particle_filter;
namespace rt = sextant::runtime;
namespace lz = sextant::localizer;
using Status = sextant::daemon_status_t;

namespace {
struct Counters {
  long odometry = 0, odometry_nonfinite = 0, odometry_backwards = 0, odometry_implausible = 0,
       odometry_rebased = 0;
  long scans = 0, scans_before_start = 0, scans_no_map = 0, scans_rejected = 0, scans_no_beams = 0,
       no_motion = 0;
  long scans_bad_geometry = 0, estimates_nonfinite = 0, global_requests = 0, scans_waited = 0;
  long scans_wait_overflow = 0, scans_wait_expired = 0, scans_wait_flushed = 0;
  long initial_poses = 0, initial_poses_bad = 0, map_builds = 0, map_build_errors = 0;
  [[nodiscard]] long drops(const lz::TileAssemblerCounters& t) const {
    return odometry_nonfinite + odometry_backwards + odometry_implausible + scans_no_map +
           scans_rejected + scans_no_beams + scans_bad_geometry + estimates_nonfinite +
           initial_poses_bad + map_build_errors + static_cast<long>(t.tiles_rejected);
  }
};

// The last odometry poses, replayed into a filter rebuilt for a new map (fixed size).
struct OdometryRing {
  static constexpr std::size_t kSize = 64;
  std::array<std::int64_t, kSize> utime{};
  std::array<pf::Pose2, kSize> pose{};
  std::size_t head = 0, count = 0;
  void push(std::int64_t t, const pf::Pose2& p) noexcept {
    const std::size_t i = (head + count) % kSize;
    utime[i] = t;
    pose[i] = p;
    if (count < kSize)
      ++count;
    else
      head = (head + 1) % kSize;
  }
};

double thread_cpu_seconds() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  lz::LocalizerConfig cfg;
  sextant::io::ParamTable params;
  lz::add_localizer_params(params, cfg);
  rt::Daemon daemon("localizer", params);
  daemon.set_description(
      "Particle-filter localization on a known grid map (--map YAML, or MAP_GRID tiles): odometry "
      "+ laser in,\n"
      "pose with covariance out (POSE_ESTIMATE), particles at a low rate (PARTICLES), status "
      "(RUNNING = localized).");

  std::unique_ptr<pf::ParticleFilter> filter;
  // Loaded inside validation so that a bad map file is a configuration error (exit 2, message
  // naming the file and field).
  auto validate = [&]() -> std::string {
    if (std::string e = cfg.validate(); !e.empty()) return e;
    if (cfg.map.empty()) return "";
    sextant::map_io::GridMap map;
    if (std::string e = sextant::map_io::read_ros_map(cfg.map, map); !e.empty()) return "map: " + e;
    if (static_cast<std::int64_t>(map.cells.size()) > cfg.map_max_cells)
      return "map: " + cfg.map + ": " + std::to_string(map.width) + " x " +
             std::to_string(map.height) +
             " cells exceed map_max_cells = " + std::to_string(cfg.map_max_cells);
    if (std::abs(map.origin_yaw) > 1e-9)
      return "map: " + cfg.map + ": field 'origin': yaw must be 0 (rotated maps are not supported)";
    const pf::GridView view{map.width,    map.height,   map.resolution,
                            map.origin_x, map.origin_y, map.cells.data()};
    try {
      filter = std::make_unique<pf::ParticleFilter>(cfg.filter_config(), view);
    } catch (const std::exception& e) {
      return "map: " + cfg.map + ": " + e.what();
    }
    return "";
  };
  if (auto rc = daemon.configure(argc, argv, validate)) return *rc;

  Counters n;
  OdometryRing recent_odometry;
  bool have_odometry = false;
  std::int64_t last_odometry_utime = 0;
  lz::OdometryGate gate(cfg.gate);
  // Accepted odometry as received (before the gate's re-basing), for the map -> odom correction.
  pf::OdometryBuffer raw_odometry(cfg.filter.odometry_buffer);
  bool estimate_finite = true;   // false after an estimate that could not be published
  bool awaiting_update = false;  // re-initialised globally: not localized before the next update
  bool pending_global = false;   // a GLOBAL_LOCALIZATION request that arrived before the map
  bool pending_initial = false;  // an INITIAL_POSE that arrived before the map
  pf::Pose2 pending_pose;
  Eigen::Matrix3d pending_cov = cfg.init_covariance();
  double cpu_total = 0.0, cpu_max = 0.0;
  long cpu_updates = 0;

  auto initialise = [&](pf::ParticleFilter& f) {
    if (pending_initial)
      f.init_gaussian(pending_pose, pending_cov);
    else if (pending_global || cfg.init == "global")
      f.init_global();
    else
      f.init_gaussian({cfg.init_x, cfg.init_y, pf::wrap_angle(cfg.init_theta)},
                      cfg.init_covariance());
    pending_initial = false;
    pending_global = false;
  };
  auto localized = [&] {
    return filter && estimate_finite && !awaiting_update && filter->estimate().localized;
  };
  auto update_state = [&] {
    daemon.set_state(localized() ? Status::STATE_RUNNING : Status::STATE_DEGRADED);
  };
  if (filter) initialise(*filter);
  update_state();

  // A complete new map version: rebuild the filter (likelihood field, free cells: this
  // allocates, once per version), keep a localized estimate, replay the recent odometry.
  auto rebuild = [&](const pf::GridView& view) {
    std::unique_ptr<pf::ParticleFilter> next;
    try {
      next = std::make_unique<pf::ParticleFilter>(cfg.filter_config(), view);
    } catch (const std::exception& e) {
      ++n.map_build_errors;
      daemon.report_error(std::string("MAP_GRID map rejected: ") + e.what());
      return false;
    }
    for (std::size_t i = 0; i < recent_odometry.count; ++i) {
      const std::size_t k = (recent_odometry.head + i) % OdometryRing::kSize;
      next->add_odometry(recent_odometry.utime[k], recent_odometry.pose[k]);
    }
    if (localized() && !pending_initial && !pending_global) {
      // Carried to the newest odometry; the covariance floor keeps the Cholesky factor defined.
      const pf::Pose2 p = filter->pose_at(last_odometry_utime);
      const Eigen::Matrix3d c =
          filter->estimate().covariance +
          Eigen::Vector3d(0.02 * 0.02, 0.02 * 0.02, 0.01 * 0.01).asDiagonal().toDenseMatrix();
      next->init_gaussian(p, c);
    } else {
      initialise(*next);
    }
    filter = std::move(next);
    ++n.map_builds;
    update_state();
    return true;
  };

  auto pose_pub = daemon.publisher<sextant::pose2d_t>(cfg.pose_out);
  auto particles_pub = daemon.publisher<sextant::particle_set_t>(cfg.particles_out);
  auto map_to_odom_pub = daemon.publisher<sextant::pose2d_t>(cfg.map_to_odom_out);
  sextant::pose2d_t pose_msg{};  // value-initialised: lockstep outputs must be byte-identical
  pose_msg.frame = cfg.map_frame;
  pose_msg.child_frame = cfg.base_frame;
  sextant::pose2d_t map_to_odom_msg{};
  map_to_odom_msg.frame = cfg.map_frame;
  map_to_odom_msg.child_frame = cfg.odom_frame;
  sextant::particle_set_t particles_msg{};
  particles_msg.frame = cfg.map_frame;
  lz::reserve_particle_set(cfg.particles_max_published, particles_msg);

  // One scan through the filter: update, then the estimate at the scan's time.
  auto process_scan = [&](const sextant::laser_scan_t& m) -> rt::Outcome {
    if (!filter) {
      ++n.scans_no_map;
      return rt::Outcome::kDropped;
    }
    if (const char* why = lz::scan_geometry_problem(m); why != nullptr) {
      ++n.scans_bad_geometry;
      daemon.report_error(why);
      return rt::Outcome::kDropped;
    }
    const double t0 = thread_cpu_seconds();
    const pf::UpdateResult r = filter->update(lz::scan_view(m));
    if (r == pf::UpdateResult::kUpdated) {
      awaiting_update = false;
      const double dt = thread_cpu_seconds() - t0;
      cpu_total += dt;
      cpu_max = dt > cpu_max ? dt : cpu_max;
      ++cpu_updates;
    }
    if (r == pf::UpdateResult::kRejected) {  // oversize, time going backwards, no odometry (the
                                             // core's Stats say which)
      ++n.scans_rejected;
      return rt::Outcome::kDropped;
    }
    if (r == pf::UpdateResult::kNoMotion) ++n.no_motion;
    // The estimate at the scan's time (motion since the last update by odometry), as the
    // offline evaluation records it.
    const pf::Pose2 pose = filter->pose_at(m.utime);
    const Eigen::Matrix3d& cov = filter->estimate().covariance;
    estimate_finite = pose.finite() && cov.allFinite();
    if (!estimate_finite) {
      ++n.estimates_nonfinite;
      update_state();
      return rt::Outcome::kDropped;
    }
    lz::fill_pose(m.utime, pose, cov, pose_msg);
    pose_pub.publish(pose_msg);
    // The correction for controllers that run in the odometry frame: the raw odometry at the
    // scan time (the covariance is the estimate's; the odometry pose is taken as exact).
    if (const auto odom = raw_odometry.at(m.utime, cfg.filter.max_odometry_hold_us)) {
      lz::fill_pose(m.utime, lz::map_to_odom(pose, *odom), cov, map_to_odom_msg);
      map_to_odom_pub.publish(map_to_odom_msg);
    }
    update_state();
    if (r == pf::UpdateResult::kMotionOnly) {
      ++n.scans_no_beams;
      return rt::Outcome::kDropped;
    }
    return rt::Outcome::kProcessed;
  };

  // Scans waiting for odometry at or after their time (scan_wait_for_odometry), oldest first, in a
  // ring reserved at start to the largest scan the filter accepts: holding a scan never
  // allocates. A slot holds what the filter reads of a scan (scan_view(): stamp, angles, range
  // limits, ranges), not its frame name or intensities.
  const std::size_t max_ranges = static_cast<std::size_t>(cfg.filter.max_scan_ranges);
  struct WaitingScan {
    sextant::laser_scan_t scan;
    std::int64_t held_at = 0;  // daemon time when it began to wait [us]
  };
  std::vector<WaitingScan> waiting(
      cfg.scan_wait_for_odometry ? static_cast<std::size_t>(cfg.scan_wait_max_scans) : 0);
  for (WaitingScan& w : waiting) w.scan.ranges.reserve(max_ranges);
  const auto max_wait_us = static_cast<std::int64_t>(cfg.scan_wait_max_s * 1e6);
  std::size_t waiting_head = 0, waiting_count = 0;
  auto hold = [&](const sextant::laser_scan_t& m) {
    WaitingScan& w = waiting[(waiting_head + waiting_count) % waiting.size()];
    w.scan.utime = m.utime;
    w.scan.angle_min = m.angle_min;
    w.scan.angle_increment = m.angle_increment;
    w.scan.range_min = m.range_min;
    w.scan.range_max = m.range_max;
    w.scan.ranges.assign(m.ranges.begin(), m.ranges.end());  // within the reserved capacity
    w.scan.nranges = m.nranges;
    w.held_at = daemon.now_utime();
    ++waiting_count;
  };
  auto use_oldest_waiting = [&] {
    const WaitingScan& w = waiting[waiting_head];
    waiting_head = (waiting_head + 1) % waiting.size();
    --waiting_count;
    (void)process_scan(w.scan);
  };
  auto use_waiting_until = [&](std::int64_t utime) {
    while (waiting_count > 0 && waiting[waiting_head].scan.utime <= utime) use_oldest_waiting();
  };
  auto use_all_waiting = [&] {
    n.scans_wait_flushed += static_cast<long>(waiting_count);
    while (waiting_count > 0) use_oldest_waiting();
  };
  // Scans that waited scan_wait_max_s go with the odometry there is (a producer that stopped);
  // so do scans held before the daemon clock stepped back (live: the wall clock was set back).
  auto use_expired_waiting = [&](std::int64_t now) {
    while (waiting_count > 0 && (now - waiting[waiting_head].held_at >= max_wait_us ||
                                 now < waiting[waiting_head].held_at)) {
      ++n.scans_wait_expired;
      use_oldest_waiting();
    }
  };
  if (!waiting.empty()) daemon.every(0.1, [&](std::int64_t now) { use_expired_waiting(now); });

  daemon.subscribe<sextant::odometry2d_t>(
      cfg.odom_in, [&](const sextant::odometry2d_t& m) -> rt::Outcome {
        ++n.odometry;
        const pf::Pose2 p{m.x, m.y, m.theta};
        if (!p.finite()) {
          ++n.odometry_nonfinite;
          return rt::Outcome::kDropped;
        }
        if (have_odometry && m.utime <= last_odometry_utime) {
          ++n.odometry_backwards;
          return rt::Outcome::kDropped;
        }
        pf::Pose2 corrected;
        const lz::GateResult g = gate.check(m.utime, p, corrected);
        if (g == lz::GateResult::kRejected) {
          ++n.odometry_implausible;
          return rt::Outcome::kDropped;
        }
        if (g == lz::GateResult::kRebased) {
          ++n.odometry_rebased;
          raw_odometry.clear();  // no interpolation across the jump
        }
        have_odometry = true;
        last_odometry_utime = m.utime;
        raw_odometry.push(m.utime, p);
        recent_odometry.push(m.utime, corrected);
        if (filter) filter->add_odometry(m.utime, corrected);
        use_waiting_until(m.utime);  // the scans this odometry brackets now
        return rt::Outcome::kProcessed;
      });

  // A clock step the runtime confirmed (runtime/time_guard.hpp) on the odometry or the scans:
  // nothing of the old time base may be interpolated into the new one.
  daemon.on_time_jump([&](const rt::TimeJump& j) {
    if (j.channel != cfg.odom_in && j.channel != cfg.scan_in) return;
    use_all_waiting();  // scans of the old time base, with the odometry of the old time base
    have_odometry = false;
    gate = lz::OdometryGate(cfg.gate);
    raw_odometry.clear();
    recent_odometry = OdometryRing{};
    if (filter) filter->reset_time_base();
  });

  daemon.subscribe<sextant::laser_scan_t>(
      cfg.scan_in, [&](const sextant::laser_scan_t& m) -> rt::Outcome {
        ++n.scans;
        if (m.utime < cfg.start_utime) {
          ++n.scans_before_start;
          return rt::Outcome::kProcessed;
        }
        if (waiting.empty()) return process_scan(m);
        // A scan the filter would drop (no map yet, bad geometry, oversize) is dropped now and does
        // not disturb the waiting ones.
        if (!filter || m.ranges.size() > max_ranges || lz::scan_geometry_problem(m) != nullptr)
          return process_scan(m);
        use_expired_waiting(daemon.now_utime());
        // A scan waits behind the ones already waiting (scans are used in order) or when it is
        // newer than the newest odometry.
        if (waiting_count > 0 || !have_odometry || m.utime > last_odometry_utime) {
          if (waiting_count ==
              waiting.size()) {  // full: the oldest goes with the odometry there is
            ++n.scans_wait_overflow;
            use_oldest_waiting();
          }
          hold(m);
          ++n.scans_waited;
          return rt::Outcome::kProcessed;
        }
        return process_scan(m);
      });

  daemon.subscribe<sextant::pose2d_t>(
      cfg.initial_pose_in, [&](const sextant::pose2d_t& m) -> rt::Outcome {
        pf::Pose2 p;
        Eigen::Matrix3d c;
        if ((!m.frame.empty() && m.frame != cfg.map_frame) ||
            !lz::initial_pose(m, cfg.init_covariance(), p, c)) {
          ++n.initial_poses_bad;
          daemon.report_error(
              "INITIAL_POSE rejected: frame not map_frame, non-finite pose or covariance not SPD");
          return rt::Outcome::kDropped;
        }
        ++n.initial_poses;
        if (filter) {
          filter->init_gaussian(p, c);
          estimate_finite = true;
          update_state();
        } else {
          pending_global = false;
          pending_initial = true;
          pending_pose = p;
          pending_cov = c;
        }
        return rt::Outcome::kProcessed;
      });

  daemon.subscribe<sextant::pose2d_t>(cfg.global_localization_in,
                                      [&](const sextant::pose2d_t&) -> rt::Outcome {
                                        ++n.global_requests;
                                        if (filter) {
                                          filter->init_global();
                                          estimate_finite = true;
                                          awaiting_update = true;
                                          update_state();
                                        } else {
                                          pending_global = true;
                                          pending_initial = false;
                                        }
                                        return rt::Outcome::kProcessed;
                                      });

  std::unique_ptr<lz::TileAssembler> tiles;
  if (cfg.map.empty()) {
    tiles = std::make_unique<lz::TileAssembler>(cfg.map_max_cells, cfg.map_max_tiles);
    daemon.subscribe<sextant::occupancy_grid_t>(
        cfg.map_in, [&](const sextant::occupancy_grid_t& m) -> rt::Outcome {
          switch (tiles->add(m)) {
            case lz::TileResult::kRejected:
              daemon.report_error(tiles->error());
              return rt::Outcome::kDropped;
            case lz::TileResult::kComplete:
              return rebuild(tiles->view()) ? rt::Outcome::kProcessed : rt::Outcome::kDropped;
            default:
              return rt::Outcome::kProcessed;
          }
        });
  }

  daemon.every(cfg.particles_period, [&](std::int64_t now) {
    if (!filter) return;
    lz::fill_particle_set(now, *filter, cfg.particles_max_published, particles_msg);
    particles_msg.localized = localized() ? 1 : 0;
    particles_pub.publish(particles_msg);
  });

  const lz::TileAssemblerCounters no_tiles;
  daemon.set_detail([&](std::string& d) {
    const lz::TileAssemblerCounters& t = tiles ? tiles->counters() : no_tiles;
    const pf::Stats* s = filter ? &filter->stats() : nullptr;
    const pf::Estimate no_estimate;
    const pf::Estimate& e = filter ? filter->estimate() : no_estimate;
    char buf[1700];
    std::snprintf(
        buf, sizeof buf,
        "localized=%d particles=%d neff=%.1f updates=%llu drops=%ld scans=%ld no_motion=%ld "
        "scans_rejected=%ld scans_no_beams=%ld scans_no_map=%ld odometry=%ld "
        "odometry_nonfinite=%ld "
        "odometry_backwards=%ld initial_poses=%ld initial_poses_bad=%ld map_builds=%ld "
        "map_tiles_rejected=%llu map_versions_too_large=%llu map_versions_abandoned=%llu "
        "scans_before_start=%ld "
        "odometry_implausible=%ld odometry_rebased=%ld scans_bad_geometry=%ld "
        "estimates_nonfinite=%ld "
        "global_requests=%ld modes=%d mode_weights=%.3f,%.3f mode1=%.3f,%.3f,%.4f "
        "mode2=%.3f,%.3f,%.4f "
        "inlier_fraction=%.3f scans_waited=%ld scans_waiting=%zu scans_wait_overflow=%ld "
        "scans_wait_expired=%ld scans_wait_flushed=%ld",
        localized() ? 1 : 0, filter ? filter->particle_count() : 0,
        filter ? filter->effective_sample_size() : 0.0,
        static_cast<unsigned long long>(s ? s->updates : 0), n.drops(t), n.scans, n.no_motion,
        n.scans_rejected, n.scans_no_beams, n.scans_no_map, n.odometry, n.odometry_nonfinite,
        n.odometry_backwards, n.initial_poses, n.initial_poses_bad, n.map_builds,
        static_cast<unsigned long long>(t.tiles_rejected),
        static_cast<unsigned long long>(t.versions_too_large),
        static_cast<unsigned long long>(t.versions_abandoned), n.scans_before_start,
        n.odometry_implausible, n.odometry_rebased, n.scans_bad_geometry, n.estimates_nonfinite,
        n.global_requests, e.modes, e.top_modes[0].weight, e.top_modes[1].weight,
        e.top_modes[0].pose.x, e.top_modes[0].pose.y, e.top_modes[0].pose.theta,
        e.top_modes[1].pose.x, e.top_modes[1].pose.y, e.top_modes[1].pose.theta, e.inlier_fraction,
        n.scans_waited, waiting_count, n.scans_wait_overflow, n.scans_wait_expired,
        n.scans_wait_flushed);
    d.append(buf);
  });
  daemon.on_shutdown([&] {
    use_all_waiting();  // the last scans of a log whose odometry ended before them
    // CPU figures go to stderr only: lockstep outputs must not depend on the machine.
    std::fprintf(
        stderr, "localizer: %ld filter updates, CPU per update mean %.3f ms, max %.3f ms\n",
        cpu_updates, cpu_updates > 0 ? 1e3 * cpu_total / static_cast<double>(cpu_updates) : 0.0,
        1e3 * cpu_max);
  });
  return daemon.run();
}
