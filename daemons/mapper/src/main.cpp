// mapper: 2D occupancy grid mapping from laser scans with known poses.
// Subscribes laser scans (sextant::laser_scan_t) and poses (sextant::pose2d_t) of the sensor or
// of the robot (then set sensor_x/y/yaw), associates each scan with the pose interpolated at
// its time (rejecting scans whose pose is too old or missing), integrates it into
// sextant::occupancy_grid, publishes the grid as zlib-compressed tiles (occupancy_grid_t) at
// publish_period, and saves snapshots (PGM+YAML raw for restore, trinary view, PNG) atomically
// every snapshot_period and on SIGINT/SIGTERM; on start it restores the last snapshot.
// The pose source is a channel: POSE_RECORDED (log player), the localizer's or the ICP
// odometry's output.
#include <sextant/laser_scan_t.hpp>
#include <sextant/occupancy_grid_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/runtime/daemon.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sextant/mapper/grid_snapshot.hpp"
#include "sextant/mapper/grid_tiles.hpp"
#include "sextant/mapper/pose_buffer.hpp"
#include "sextant/occupancy_grid/occupancy_grid.hpp"

namespace og = sextant::occupancy_grid;
namespace rt = sextant::runtime;

namespace {
struct Config {
  std::string scan_in = "LIDAR_FRONT";     // log player's front laser channel
  std::string pose_in = "POSE_RECORDED";   // log player's recorded (laser) pose channel
  std::string grid_out = "MAP_GRID";
  std::string traversal = "bresenham";     // or "dda" (OctoMap-consistent rays)
  double max_pose_gap = 0.25;              // [s] scan-to-pose time tolerance (CARMEN scans ~5 Hz)
  int pending_scans = 16;                  // scans waiting for a newer pose
  double publish_period = 10.0;            // [s] grid tiles (a 2000^2 map is ~0.1 s of CPU)
  int tile_side = 256;                     // 256^2 = MAX_TILE_CELLS
  std::string snapshot_dir;                // "" = no snapshots
  double snapshot_period = 30.0;           // [s]
  og::GridConfig grid;
  std::string validate() const {
    if (scan_in == pose_in) return "pose_in: must differ from scan_in";
    if (traversal != "bresenham" && traversal != "dda") return "traversal: want bresenham or dda";
    if (tile_side * tile_side > sextant::occupancy_grid_t::MAX_TILE_CELLS) return "tile_side: tile exceeds MAX_TILE_CELLS";
    return grid.validate();
  }
};

struct Counters {
  long scans = 0, inserted = 0, no_pose = 0, bad_pose = 0, bad_scan = 0, saves = 0, save_errors = 0;
};
}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  cfg.grid.no_return_free_range = cfg.grid.max_range;
  rt::ParamTable p;
  p.add_channel("scan_in", "laser scans (sextant::laser_scan_t)", &cfg.scan_in);
  p.add_channel("pose_in", "poses (sextant::pose2d_t) of the sensor, or of the robot with sensor_*", &cfg.pose_in);
  p.add_channel("grid_out", "grid tiles (sextant::occupancy_grid_t)", &cfg.grid_out);
  p.add("resolution", "cell side [m]", &cfg.grid.resolution, 0.001, 10.0);
  p.add("origin_x", "lower-left corner of cell (0,0) [m]", &cfg.grid.origin_x, -1e6, 1e6);
  p.add("origin_y", "lower-left corner of cell (0,0) [m]", &cfg.grid.origin_y, -1e6, 1e6);
  p.add("width", "columns [cells]", &cfg.grid.width, 1, 1 << 20);
  p.add("height", "rows [cells]", &cfg.grid.height, 1, 1 << 20);
  p.add("max_range", "beams longer: free up to it, no endpoint [m]", &cfg.grid.max_range, 0.01, 1000.0);
  p.add("no_return_free_range", "no-return readings mark free up to this; 0 ignores them [m]",
        &cfg.grid.no_return_free_range, 0.0, 1000.0);
  p.add("min_range", "readings below are invalid [m]", &cfg.grid.min_range, 0.0, 1000.0);
  p.add("prob_hit", "inverse sensor model, hit", &cfg.grid.prob_hit, 0.5, 1.0);
  p.add("prob_miss", "inverse sensor model, miss", &cfg.grid.prob_miss, 0.0, 0.5);
  p.add("clamp_min", "log-odds clamping, low probability", &cfg.grid.clamp_min, 0.0, 1.0);
  p.add("clamp_max", "log-odds clamping, high probability", &cfg.grid.clamp_max, 0.0, 1.0);
  p.add("sensor_x", "sensor offset in the pose's child frame, forward [m]", &cfg.grid.sensor_x, -100.0, 100.0);
  p.add("sensor_y", "sensor offset, left [m]", &cfg.grid.sensor_y, -100.0, 100.0);
  p.add("sensor_yaw", "sensor offset, yaw [rad]", &cfg.grid.sensor_yaw, -10.0, 10.0);
  p.add("max_beams", "largest scan accepted [beams]", &cfg.grid.max_beams, 1, 1 << 16);
  p.add("traversal", "ray tracing: bresenham or dda", &cfg.traversal);
  p.add("max_pose_gap", "scans farther than this from a pose are rejected [s]", &cfg.max_pose_gap, 0.0, 60.0);
  p.add("pending_scans", "scans buffered while waiting for a newer pose", &cfg.pending_scans, 1, 1024);
  p.add("publish_period", "grid publication period [s]", &cfg.publish_period, 0.05, 3600.0);
  p.add("tile_side", "tile side [cells]", &cfg.tile_side, 16, 256);
  p.add("snapshot_dir", "snapshot directory (\"\" = none); restored at start", &cfg.snapshot_dir);
  p.add("snapshot_period", "snapshot period [s]", &cfg.snapshot_period, 0.1, 86400.0);

  rt::Daemon daemon("mapper", p);
  daemon.set_description("2D occupancy grid mapping from laser scans with known poses");
  if (auto rc = daemon.configure(argc, argv, [&] { return cfg.validate(); })) return *rc;
  cfg.grid.traversal = cfg.traversal == "dda" ? og::RayTraversal::kExactDda : og::RayTraversal::kBresenham;

  og::OccupancyGrid grid(cfg.grid);
  Counters n;
  if (!cfg.snapshot_dir.empty()) {
    const std::string e = sextant::mapper::load_grid_snapshot(cfg.snapshot_dir, grid);
    if (!e.empty() && e != "absent") daemon.report_error(e);
  }
  sextant::mapper::PoseBuffer poses(512);
  const std::int64_t max_gap = static_cast<std::int64_t>(cfg.max_pose_gap * 1e6);
  // Pending scans: a ring of reused messages (ranges keep their capacity).
  std::vector<sextant::laser_scan_t> pending(static_cast<std::size_t>(cfg.pending_scans));
  for (auto& s : pending) s.ranges.reserve(static_cast<std::size_t>(cfg.grid.max_beams));
  std::size_t pend_head = 0, pend_size = 0;
  std::int64_t newest_data = 0;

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
    if (st.rejected) { ++n.bad_scan; return false; }
    ++n.inserted;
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

  daemon.subscribe<sextant::pose2d_t>(cfg.pose_in, [&](const sextant::pose2d_t& m) -> rt::Outcome {
    if (!poses.push({m.utime, m.x, m.y, m.theta})) {
      ++n.bad_pose;  // NaN, or time not increasing
      return rt::Outcome::kDropped;
    }
    flush(false);
    return rt::Outcome::kProcessed;
  });
  daemon.subscribe<sextant::laser_scan_t>(cfg.scan_in, [&](const sextant::laser_scan_t& m) -> rt::Outcome {
    ++n.scans;
    if (m.nranges > cfg.grid.max_beams || m.nranges == 0) {
      ++n.bad_scan;
      return rt::Outcome::kDropped;
    }
    if (!poses.empty() && m.utime <= poses.newest_utime()) return integrate(m) ? rt::Outcome::kProcessed : rt::Outcome::kDropped;
    if (pend_size == pending.size()) flush(true);  // poses stalled: use what we have
    pending[(pend_head + pend_size) % pending.size()] = m;
    ++pend_size;
    return rt::Outcome::kProcessed;
  });

  auto pub = daemon.publisher<sextant::occupancy_grid_t>(cfg.grid_out);
  sextant::mapper::GridTiler tiler(cfg.grid.width, cfg.grid.height, cfg.tile_side);
  std::vector<std::int8_t> cells(static_cast<std::size_t>(cfg.grid.width) * static_cast<std::size_t>(cfg.grid.height));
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
  std::vector<std::int8_t> scratch;
  auto save = [&] {
    if (cfg.snapshot_dir.empty()) return;
    const std::string e = sextant::mapper::save_grid_snapshot(cfg.snapshot_dir, grid, scratch);
    if (e.empty()) ++n.saves; else { ++n.save_errors; daemon.report_error(e); }
  };
  daemon.every(cfg.snapshot_period, [&](std::int64_t) { save(); });
  daemon.on_shutdown([&] { flush(true); save(); });
  daemon.set_detail([&](std::string& d) {
    d += "scans=" + std::to_string(n.scans) + " inserted=" + std::to_string(n.inserted) +
         " no_pose=" + std::to_string(n.no_pose) + " bad_pose=" + std::to_string(n.bad_pose) +
         " bad_scan=" + std::to_string(n.bad_scan) + " saves=" + std::to_string(n.saves) +
         " clipped_beams=" + std::to_string(grid.totals().beams_clipped);
  });
  return daemon.run();
}
