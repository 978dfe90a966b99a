// mapper: 2D occupancy grid mapping from laser scans with known poses.
// Subscribes laser scans (sextant::laser_scan_t) and poses (sextant::pose2d_t) of the sensor or
// of the robot (then set sensor_x/y/yaw), associates each scan with the pose interpolated at
// its time (rejecting scans whose pose is too old or missing), integrates it into
// sextant::occupancy_grid, publishes the grid as zlib-compressed tiles (occupancy_grid_t) at
// publish_period, and saves snapshots (PGM+YAML raw for restore, trinary view, PNG) atomically
// every snapshot_period and on SIGINT/SIGTERM; on start it restores the last snapshot.
// The pose source is a channel: POSE_RECORDED (log player), the localizer's or the ICP
// odometry's output.
// 3D: point clouds (sextant::point_cloud_t, sensor frame) with 3D sensor poses (pose3d_t),
// associated by time the same way (position interpolated, orientation slerped), inserted into
// sextant::octree_mapping (exact = insertPointCloud leaf for leaf, or fast), published as
// octomap_t (.bt payload) every octomap_period if at most octomap_max_bytes, and saved as
// map3d.ot (restored at start) + map3d.bt beside the grid snapshot.
// Restart after a crash: the verified snapshot (verified_snapshot.hpp: both maps and the newest
// scan and cloud time they hold, checksummed, committed as a whole) is restored whole or not at
// all; inputs not newer than its times are skipped, so replaying a log after kill -9 continues
// the map instead of counting the snapshotted scans twice.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <numbers>
#include <sextant/io/atomic_file.hpp>
#include <sextant/laser_scan_t.hpp>
#include <sextant/occupancy_grid_t.hpp>
#include <sextant/octomap_t.hpp>
#include <sextant/point_cloud_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/pose3d_t.hpp>
#include <sextant/runtime/daemon.hpp>
#include <string>
#include <vector>

#include "sextant/mapper/grid_snapshot.hpp"
#include "sextant/mapper/grid_tiles.hpp"
#include "sextant/mapper/octree_snapshot.hpp"
#include "sextant/mapper/pose_buffer.hpp"
#include "sextant/mapper/pose_buffer3.hpp"
#include "sextant/mapper/resume_state.hpp"
#include "sextant/mapper/verified_snapshot.hpp"
#include "sextant/occupancy_grid/occupancy_grid.hpp"
#include "sextant/octree_mapping/octree_mapper.hpp"

namespace og = sextant::occupancy_grid;
namespace om = sextant::octree_mapping;
namespace rt = sextant::runtime;

namespace {
struct Config {
  std::string scan_in = "LIDAR_FRONT";    // log player's front laser channel
  std::string pose_in = "POSE_RECORDED";  // log player's recorded (laser) pose channel
  std::string grid_out = "MAP_GRID";
  double max_pose_gap = 0.25;     // [s] scan-to-pose time tolerance (CARMEN scans ~5 Hz)
  int pending_scans = 16;         // scans waiting for a newer pose
  double publish_period = 10.0;   // [s] grid tiles (a 2000^2 map is ~0.1 s of CPU)
  int tile_side = 256;            // 256^2 = MAX_TILE_CELLS
  std::string snapshot_dir;       // "" = no snapshots
  double snapshot_period = 30.0;  // [s]
  bool resume = true;             // skip inputs already in the restored snapshot
  og::GridConfig grid;
  // 3D path.
  std::string points_in = "POINTS";           // sextant-lidar3d-sim's cloud channel
  std::string pose3d_in = "GROUND_TRUTH_3D";  // sextant-lidar3d-sim's sensor pose channel
  std::string octomap_out = "MAP_OCTOMAP";
  double max_pose3d_gap = 0.25;      // [s] as max_pose_gap (the simulator sweeps at 10 Hz)
  int pending_clouds = 4;            // clouds waiting for a newer pose
  double octomap_period = 30.0;      // [s] low rate: a building-size .bt is a few MB
  int octomap_max_bytes = 16 << 20;  // larger trees are not sent (counted); snapshots still are
  om::OctreeConfig octree;
  std::string validate() const {
    if (scan_in == pose_in) return "pose_in: must differ from scan_in";
    if (points_in == pose3d_in) return "pose3d_in: must differ from points_in";
    if (tile_side * tile_side > sextant::occupancy_grid_t::MAX_TILE_CELLS)
      return "tile_side: tile exceeds MAX_TILE_CELLS";
    if (std::string e = octree.validate(); !e.empty()) return "octree_" + e;
    if (!snapshot_dir.empty()) {
      std::error_code ec;
      const std::filesystem::file_status st = std::filesystem::status(snapshot_dir, ec);
      if (std::filesystem::exists(st) && !std::filesystem::is_directory(st))
        return "snapshot_dir: '" + snapshot_dir + "' exists and is not a directory";
    }
    return grid.validate();
  }
};

// [rad] Largest |heading| of a pose and |angle_min| of a scan accepted: 1e4 rad is ~1,600 turns;
// beyond it a heading is a corrupt value (and far beyond, at 1e10, float/double trig of it is
// noise).
constexpr double kMaxAbsAngle = 1e4;
// [rad] Largest |angle_increment|: two beams more than a turn apart are no scanner's.
constexpr double kMaxAngleIncrement = 2.0 * std::numbers::pi;

struct Counters {
  long scans = 0, inserted = 0, no_pose = 0, bad_pose = 0, bad_scan = 0, saves = 0, save_errors = 0;
  long duplicate_scans = 0;  // same stamp and ranges as the scan before: not inserted again
  long clouds = 0, clouds_inserted = 0, clouds_no_pose = 0, bad_pose3d = 0, bad_cloud = 0;
  long skipped_resumed = 0, octomaps_sent = 0, octomaps_too_big = 0;
};
}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  cfg.grid.no_return_free_range = cfg.grid.max_range;
  sextant::io::ParamTable p;
  p.add_channel("scan_in", "laser scans (sextant::laser_scan_t)", &cfg.scan_in);
  p.add_channel("pose_in", "poses (sextant::pose2d_t) of the sensor, or of the robot with sensor_*",
                &cfg.pose_in);
  p.add_channel("grid_out", "grid tiles (sextant::occupancy_grid_t)", &cfg.grid_out);
  p.add("resolution", "cell side [m]", &cfg.grid.resolution, 0.001, 10.0);
  p.add("origin_x", "lower-left corner of cell (0,0) [m]", &cfg.grid.origin_x, -1e6, 1e6);
  p.add("origin_y", "lower-left corner of cell (0,0) [m]", &cfg.grid.origin_y, -1e6, 1e6);
  p.add("width", "columns [cells]", &cfg.grid.width, 1, 1 << 20);
  p.add("height", "rows [cells]", &cfg.grid.height, 1, 1 << 20);
  p.add("max_range", "beams longer: free up to it, no endpoint [m]", &cfg.grid.max_range, 0.01,
        1000.0);
  p.add("no_return_free_range", "no-return readings mark free up to this; 0 ignores them [m]",
        &cfg.grid.no_return_free_range, 0.0, 1000.0);
  p.add("min_range", "readings below are invalid [m]", &cfg.grid.min_range, 0.0, 1000.0);
  p.add("prob_hit", "inverse sensor model, hit", &cfg.grid.prob_hit, 0.5, 1.0);
  p.add("prob_miss", "inverse sensor model, miss", &cfg.grid.prob_miss, 0.0, 0.5);
  p.add("clamp_min", "log-odds clamping, low probability", &cfg.grid.clamp_min, 0.0, 1.0);
  p.add("clamp_max", "log-odds clamping, high probability", &cfg.grid.clamp_max, 0.0, 1.0);
  p.add("sensor_x", "sensor offset in the pose's child frame, forward [m]", &cfg.grid.sensor_x,
        -100.0, 100.0);
  p.add("sensor_y", "sensor offset, left [m]", &cfg.grid.sensor_y, -100.0, 100.0);
  p.add("sensor_yaw", "sensor offset, yaw [rad]", &cfg.grid.sensor_yaw, -10.0, 10.0);
  p.add("max_beams", "largest scan accepted [beams]", &cfg.grid.max_beams, 1, 1 << 16);
  p.add_choice("traversal",
               "ray tracing: bresenham4 (4-connected, integer; OctoMap-consistent), bresenham "
               "(8-connected) or dda (exact)",
               &cfg.grid.traversal,
               {{"bresenham4", og::RayTraversal::kBresenham4},
                {"bresenham", og::RayTraversal::kBresenham},
                {"dda", og::RayTraversal::kExactDda}});
  p.add("grid_threads", "threads inserting one scan (bresenham4 only; 1 = this thread alone)",
        &cfg.grid.threads, 1, 4);
  p.add("max_pose_gap", "scans farther than this from a pose are rejected [s]", &cfg.max_pose_gap,
        0.0, 60.0);
  p.add("pending_scans", "scans buffered while waiting for a newer pose", &cfg.pending_scans, 1,
        1024);
  p.add("publish_period", "grid publication period [s]", &cfg.publish_period, 0.05, 3600.0);
  p.add("tile_side", "tile side [cells]", &cfg.tile_side, 16, 256);
  p.add("snapshot_dir", "snapshot directory (\"\" = none); restored at start", &cfg.snapshot_dir);
  p.add("snapshot_period", "snapshot period [s]", &cfg.snapshot_period, 0.1, 86400.0);
  p.add("resume", "after a restore, skip scans/clouds not newer than the snapshot's", &cfg.resume);
  p.add_channel("points_in", "point clouds (sextant::point_cloud_t, sensor frame)", &cfg.points_in);
  p.add_channel("pose3d_in", "3D sensor poses (sextant::pose3d_t, sensor -> map)", &cfg.pose3d_in);
  p.add_channel("octomap_out", "3D map (sextant::octomap_t, .bt payload)", &cfg.octomap_out);
  p.add_choice("octree_mode", "3D insertion: exact (= insertPointCloud) or fast", &cfg.octree.mode,
               {{"exact", om::InsertMode::kExact}, {"fast", om::InsertMode::kFast}});
  p.add("octree_resolution", "3D leaf size [m]", &cfg.octree.resolution, 0.001, 10.0);
  p.add("octree_max_range", "3D max range, -1 = unlimited [m]", &cfg.octree.max_range, -1.0,
        1000.0);
  p.add("octree_prob_hit", "3D sensor model, hit", &cfg.octree.prob_hit, 0.5, 1.0);
  p.add("octree_prob_miss", "3D sensor model, miss", &cfg.octree.prob_miss, 0.0, 0.5);
  p.add("octree_clamp_min", "3D clamping, low probability", &cfg.octree.clamp_min, 0.0, 1.0);
  p.add("octree_clamp_max", "3D clamping, high probability", &cfg.octree.clamp_max, 0.0, 1.0);
  p.add("octree_threads", "threads computing 3D ray keys", &cfg.octree.threads, 1, 64);
  p.add("max_points", "largest cloud accepted [points]", &cfg.octree.max_points, std::size_t{1},
        std::size_t{1} << 24);
  p.add("max_pose3d_gap", "clouds farther than this from a 3D pose are rejected [s]",
        &cfg.max_pose3d_gap, 0.0, 60.0);
  p.add("pending_clouds", "clouds buffered while waiting for a newer 3D pose", &cfg.pending_clouds,
        1, 64);
  p.add("octomap_period", "octomap_t publication period [s]", &cfg.octomap_period, 0.05, 86400.0);
  p.add("octomap_max_bytes", "larger trees are not published (bandwidth bound) [bytes]",
        &cfg.octomap_max_bytes, 1024, 1 << 30);

  rt::Daemon daemon("mapper", p);
  daemon.set_description("2D occupancy grid mapping from laser scans with known poses");
  if (auto rc = daemon.configure(argc, argv, [&] { return cfg.validate(); })) return *rc;
  if (!cfg.snapshot_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(cfg.snapshot_dir, ec);
    if (ec) {
      std::fprintf(stderr, "mapper: snapshot_dir: cannot create '%s': %s\n",
                   cfg.snapshot_dir.c_str(), ec.message().c_str());
      return 2;
    }
    // Temporaries of a save that was killed (kill -9, power loss) before its rename.
    std::string e;
    if (const std::size_t stale = sextant::map_io::remove_atomic_temp_files(cfg.snapshot_dir, e);
        stale > 0)
      std::fprintf(stderr, "mapper: %s: removed %zu temporary files of an interrupted save\n",
                   cfg.snapshot_dir.c_str(), stale);
    if (!e.empty()) daemon.report_error(e);
  }

  og::OccupancyGrid grid(cfg.grid);
  // The 3D mapper (worker threads, ~15 MB of key buffers) is made on the first cloud or restore.
  std::unique_ptr<om::OctreeMapper> octree;
  auto ensure_octree = [&]() -> om::OctreeMapper& {
    if (!octree) octree = std::make_unique<om::OctreeMapper>(cfg.octree);
    return *octree;
  };
  Counters n;
  sextant::mapper::ResumeState resume;  // what the snapshot on disk holds
  // What the start-up restore did, for the status detail: absent, restored or refused.
  const char* restore_outcome = "none";
  bool grid_has_data = false;  // restored or inserted into: the snapshot includes the grid
  if (!cfg.snapshot_dir.empty()) {
    std::string e;
    if (sextant::mapper::remove_interrupted_snapshot(cfg.snapshot_dir, e))
      std::fprintf(stderr,
                   "mapper: %s: cleaned up an interrupted save (restore.next, restore.prev)\n",
                   cfg.snapshot_dir.c_str());
    if (!e.empty()) daemon.report_error(e);
    std::unique_ptr<octomap::OcTree> restored;
    const sextant::mapper::RestoreResult r = sextant::mapper::load_verified_snapshot(
        cfg.snapshot_dir, grid, cfg.octree.resolution, restored);
    std::fprintf(stderr, "mapper: %s\n", r.message.c_str());
    switch (r.kind) {
      case sextant::mapper::RestoreResult::Kind::kAbsent:
        restore_outcome = "absent";
        break;
      case sextant::mapper::RestoreResult::Kind::kRefused:
        restore_outcome = "refused";
        daemon.report_error(r.message);
        break;
      case sextant::mapper::RestoreResult::Kind::kRestored:
        restore_outcome = "restored";
        resume = r.resume;
        grid_has_data = r.grid;
        // The resolution was checked by the restore, so reset_tree accepts it.
        if (restored && !ensure_octree().reset_tree(std::move(restored)))
          daemon.report_error("octree restore failed");
        break;
    }
  }
  sextant::mapper::ResumeState skip_until = cfg.resume ? resume : sextant::mapper::ResumeState{};
  bool grid_dirty = false, octree_dirty = false;  // changed since the last snapshot
  bool octree_changed_since_publish = false;
  sextant::mapper::PoseBuffer poses(512);
  const std::int64_t max_gap = static_cast<std::int64_t>(cfg.max_pose_gap * 1e6);
  // Pending scans: a ring of reused messages (ranges keep their capacity).
  std::vector<sextant::laser_scan_t> pending(static_cast<std::size_t>(cfg.pending_scans));
  for (auto& s : pending) s.ranges.reserve(static_cast<std::size_t>(cfg.grid.max_beams));
  std::size_t pend_head = 0, pend_size = 0;
  std::int64_t newest_data = std::max<std::int64_t>(0, resume.grid_utime);

  auto integrate = [&](const sextant::laser_scan_t& scan) -> bool {
    sextant::mapper::StampedPose2 at;
    if (poses.at(scan.utime, max_gap, at) != sextant::mapper::PoseLookup::kOk) {
      ++n.no_pose;
      return false;
    }
    og::ScanView v;
    v.ranges = scan.ranges;
    v.angle_min = scan.angle_min;
    v.angle_increment = scan.angle_increment;
    v.range_min = scan.range_min;
    v.range_max = scan.range_max;
    const og::InsertStats st = grid.insert_scan({at.x, at.y, at.theta}, v);
    if (st.rejected) {
      ++n.bad_scan;
      return false;
    }
    ++n.inserted;
    grid_dirty = true;
    grid_has_data = true;
    newest_data = std::max(newest_data, scan.utime);
    return true;
  };
  // Integrates pending scans that now have a pose at or after their time.
  auto flush = [&](bool all) {
    while (pend_size > 0) {
      const sextant::laser_scan_t& s = pending[pend_head];
      if (!all && s.utime > poses.newest_utime()) break;
      (void)integrate(s);
      pend_head = (pend_head + 1) % pending.size();
      --pend_size;
    }
  };

  // The previous scan's stamp and ranges: a repeated message (same stamp, same ranges) is
  // rejected rather than inserted twice.
  bool have_last_scan = false;
  std::int64_t last_scan_utime = 0;
  std::vector<float> last_scan_ranges;
  last_scan_ranges.reserve(static_cast<std::size_t>(cfg.grid.max_beams));

  daemon.subscribe<sextant::pose2d_t>(cfg.pose_in, [&](const sextant::pose2d_t& m) -> rt::Outcome {
    if (!(std::abs(m.theta) <= kMaxAbsAngle)) {
      ++n.bad_pose;  // a heading no pose has (1e10 rad: sin/cos of it are noise)
      return rt::Outcome::kDropped;
    }
    if (!poses.push({m.utime, m.x, m.y, m.theta})) {
      ++n.bad_pose;  // NaN, or time not increasing
      return rt::Outcome::kDropped;
    }
    flush(false);
    return rt::Outcome::kProcessed;
  });
  daemon.subscribe<sextant::laser_scan_t>(
      cfg.scan_in, [&](const sextant::laser_scan_t& m) -> rt::Outcome {
        ++n.scans;
        if (m.nranges > cfg.grid.max_beams || m.nranges == 0) {
          ++n.bad_scan;
          return rt::Outcome::kDropped;
        }
        // Geometry no sensor has: every beam at one angle, or angles beyond any heading.
        if (m.angle_increment == 0.0f || !(std::abs(m.angle_increment) <= kMaxAngleIncrement) ||
            !(std::abs(m.angle_min) <= kMaxAbsAngle)) {
          ++n.bad_scan;
          return rt::Outcome::kDropped;
        }
        if (have_last_scan && m.utime == last_scan_utime &&
            m.ranges.size() == last_scan_ranges.size() &&
            std::memcmp(m.ranges.data(), last_scan_ranges.data(),
                        m.ranges.size() * sizeof(float)) == 0) {
          ++n.duplicate_scans;
          return rt::Outcome::kDropped;
        }
        have_last_scan = true;
        last_scan_utime = m.utime;
        last_scan_ranges.assign(m.ranges.begin(), m.ranges.end());  // within the reserved capacity
        if (m.utime <= skip_until.grid_utime) {
          ++n.skipped_resumed;  // already in the restored snapshot
          return rt::Outcome::kProcessed;
        }
        if (!poses.empty() && m.utime <= poses.newest_utime())
          return integrate(m) ? rt::Outcome::kProcessed : rt::Outcome::kDropped;
        if (pend_size == pending.size()) flush(true);  // poses stalled: use what we have
        pending[(pend_head + pend_size) % pending.size()] = m;
        ++pend_size;
        return rt::Outcome::kProcessed;
      });

  auto pub = daemon.publisher<sextant::occupancy_grid_t>(cfg.grid_out);
  sextant::mapper::GridTiler tiler(cfg.grid.width, cfg.grid.height, cfg.tile_side);
  std::vector<std::int8_t> cells(static_cast<std::size_t>(cfg.grid.width) *
                                 static_cast<std::size_t>(cfg.grid.height));
  sextant::occupancy_grid_t tile{};
  tile.frame = "map";
  tile.resolution = static_cast<float>(cfg.grid.resolution);
  tile.origin_x = cfg.grid.origin_x;
  tile.origin_y = cfg.grid.origin_y;
  tile.origin_theta = 0.0;
  daemon.every(cfg.publish_period, [&](std::int64_t now) {
    if (!grid.export_occupancy(cells)) return;
    tile.utime = now;
    tile.map_utime = newest_data;
    (void)tiler.publish(cells, tile, [&](const sextant::occupancy_grid_t& t) { pub.publish(t); });
  });

  // 3D path: the same time association as the 2D one, with clouds converted on arrival into a
  // ring of reused point buffers.
  sextant::mapper::PoseBuffer3 poses3(512);
  const std::int64_t max_gap3 = static_cast<std::int64_t>(cfg.max_pose3d_gap * 1e6);
  struct PendingCloud {
    std::int64_t utime = 0;
    std::vector<Eigen::Vector3f> points;
  };
  std::vector<PendingCloud> clouds(static_cast<std::size_t>(cfg.pending_clouds));
  std::size_t cloud_head = 0, cloud_size = 0;
  std::int64_t newest_cloud = std::max<std::int64_t>(0, resume.octree_utime);
  auto integrate_cloud = [&](const PendingCloud& c) {
    sextant::mapper::StampedPose3 at;
    if (poses3.at(c.utime, max_gap3, at) != sextant::mapper::PoseLookup::kOk) {
      ++n.clouds_no_pose;
      return;
    }
    const om::CloudStats st = ensure_octree().insert_cloud(c.points, {at.position, at.orientation});
    if (st.rejected) {
      ++n.bad_cloud;
      return;
    }
    ++n.clouds_inserted;
    octree_dirty = true;
    octree_changed_since_publish = true;
    newest_cloud = std::max(newest_cloud, c.utime);
  };
  auto flush_clouds = [&](bool all) {
    while (cloud_size > 0) {
      const PendingCloud& c = clouds[cloud_head];
      if (!all && c.utime > poses3.newest_utime()) break;
      integrate_cloud(c);
      cloud_head = (cloud_head + 1) % clouds.size();
      --cloud_size;
    }
  };
  daemon.subscribe<sextant::pose3d_t>(
      cfg.pose3d_in, [&](const sextant::pose3d_t& m) -> rt::Outcome {
        sextant::mapper::StampedPose3 p;
        p.utime = m.utime;
        p.position = {m.position[0], m.position[1], m.position[2]};
        p.orientation = Eigen::Quaterniond(m.orientation[0], m.orientation[1], m.orientation[2],
                                           m.orientation[3]);
        if (!poses3.push(p)) {
          ++n.bad_pose3d;  // NaN, not a unit quaternion, or time not increasing
          return rt::Outcome::kDropped;
        }
        flush_clouds(false);
        return rt::Outcome::kProcessed;
      });
  daemon.subscribe<sextant::point_cloud_t>(
      cfg.points_in, [&](const sextant::point_cloud_t& m) -> rt::Outcome {
        ++n.clouds;
        if (m.npoints <= 0 || static_cast<std::size_t>(m.npoints) > cfg.octree.max_points) {
          ++n.bad_cloud;
          return rt::Outcome::kDropped;
        }
        if (m.utime <= skip_until.octree_utime) {
          ++n.skipped_resumed;
          return rt::Outcome::kProcessed;
        }
        if (cloud_size == clouds.size()) flush_clouds(true);  // poses stalled: use what we have
        PendingCloud& c = clouds[(cloud_head + cloud_size) % clouds.size()];
        ++cloud_size;
        c.utime = m.utime;
        c.points.resize(static_cast<std::size_t>(m.npoints));
        for (std::size_t i = 0; i < c.points.size(); ++i) {
          const std::vector<float>& q =
              m.points[i];  // the decoder made each inner vector of size 3
          c.points[i] = Eigen::Vector3f(q[0], q[1], q[2]);
        }
        flush_clouds(false);
        return rt::Outcome::kProcessed;
      });
  auto pub3 = daemon.publisher<sextant::octomap_t>(cfg.octomap_out);
  sextant::octomap_t omsg{};
  omsg.frame = "map";
  omsg.binary = true;
  std::string bt;
  daemon.every(cfg.octomap_period, [&](std::int64_t now) {
    if (!octree || !octree_changed_since_publish) return;
    const octomap::OcTree& tree = octree->tree();
    sextant::mapper::serialize_octree_binary(tree, bt);
    if (bt.size() > static_cast<std::size_t>(cfg.octomap_max_bytes)) {
      ++n.octomaps_too_big;
      return;
    }
    omsg.utime = now;
    omsg.resolution = tree.getResolution();
    omsg.size = static_cast<std::int32_t>(bt.size());
    omsg.data.assign(bt.begin(), bt.end());
    if (pub3.publish(omsg)) ++n.octomaps_sent;
    octree_changed_since_publish = false;
  });

  std::vector<std::int8_t> scratch;
  std::string octree_buffer;
  auto save = [&] {
    if (cfg.snapshot_dir.empty() || (!grid_dirty && !octree_dirty)) return;
    auto done = [&](const std::string& e) {
      if (e.empty())
        ++n.saves;
      else {
        ++n.save_errors;
        daemon.report_error(e);
      }
      return e.empty();
    };
    const bool grid_changed = grid_dirty;
    const bool octree_changed = octree_dirty && octree;
    // First the snapshot a restart restores: both maps and the resume point, committed as a
    // whole. Then the files for people and map_server: were they written first, a kill before the
    // first commit would leave map.yaml without restore/, which a restart refuses as an older
    // mapper's snapshot instead of starting afresh.
    const sextant::mapper::ResumeState next{newest_data, newest_cloud};
    if (done(sextant::mapper::save_verified_snapshot(
            cfg.snapshot_dir, grid_has_data ? &grid : nullptr, octree ? &octree->tree() : nullptr,
            next, scratch, octree_buffer))) {
      grid_dirty = octree_dirty = false;
      resume = next;
    }
    if (grid_changed)
      (void)done(sextant::mapper::save_grid_snapshot(cfg.snapshot_dir, grid, scratch));
    if (octree_changed)
      (void)done(
          sextant::mapper::save_octree_snapshot(cfg.snapshot_dir, octree->tree(), octree_buffer));
  };
  daemon.every(cfg.snapshot_period, [&](std::int64_t) { save(); });
  daemon.on_shutdown([&] {
    flush(true);
    flush_clouds(true);
    save();
  });
  // A time jump the runtime confirmed on an input (runtime/time_guard.hpp): the buffered poses
  // and the waiting scans or clouds belong to the old time base. Waiting data that still has a
  // pose is integrated first, then the buffers start again from the new time.
  daemon.on_time_jump([&](const rt::TimeJump& j) {
    // The resume point of a restored snapshot is a time of the old base too: no longer skip.
    if (j.channel == cfg.scan_in || j.channel == cfg.pose_in) {
      flush(true);
      poses.clear();
      skip_until.grid_utime = INT64_MIN;
    }
    if (j.channel == cfg.points_in || j.channel == cfg.pose3d_in) {
      flush_clouds(true);
      poses3.clear();
      skip_until.octree_utime = INT64_MIN;
    }
  });
  daemon.set_detail([&](std::string& d) {
    d += "scans=" + std::to_string(n.scans) + " inserted=" + std::to_string(n.inserted) +
         " no_pose=" + std::to_string(n.no_pose) + " bad_pose=" + std::to_string(n.bad_pose) +
         " bad_scan=" + std::to_string(n.bad_scan) + " saves=" + std::to_string(n.saves) +
         " clipped_beams=" + std::to_string(grid.totals().beams_clipped) +
         " clouds=" + std::to_string(n.clouds) +
         " clouds_inserted=" + std::to_string(n.clouds_inserted) +
         " clouds_no_pose=" + std::to_string(n.clouds_no_pose) +
         " bad_pose3d=" + std::to_string(n.bad_pose3d) +
         " bad_cloud=" + std::to_string(n.bad_cloud) +
         " skipped_resumed=" + std::to_string(n.skipped_resumed) +
         " octomaps_sent=" + std::to_string(n.octomaps_sent) +
         " octomaps_too_big=" + std::to_string(n.octomaps_too_big);
    // Listed only when it happened, so logs without repeated scans keep their status text.
    if (n.duplicate_scans > 0) d += " duplicate_scans=" + std::to_string(n.duplicate_scans);
    if (n.save_errors > 0) d += " save_errors=" + std::to_string(n.save_errors);
    d += " restore=";
    d += restore_outcome;
  });
  return daemon.run();
}
