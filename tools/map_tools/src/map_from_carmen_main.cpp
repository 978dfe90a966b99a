// sextant-map-from-carmen: builds a 2D occupancy grid from a CARMEN log with known laser poses
// (e.g. ../shared/data/radish/intel-corrected.log.gz) using sextant::occupancy_grid, and writes
// ROS map_server PGM+YAML, a PNG render and the laser trajectory as TUM.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sextant/datasets/carmen_reader.hpp>
#include <sextant/io/map_crop.hpp>
#include <sextant/io/ros_map.hpp>
#include <sextant/map_picture/map_picture.hpp>
#include <string>
#include <system_error>
#include <vector>

#include "sextant/io/params.hpp"
#include "sextant/map_tools/tum_trajectory.hpp"
#include "sextant/occupancy_grid/occupancy_grid.hpp"

namespace og = sextant::occupancy_grid;
namespace ds = sextant::datasets;

namespace {

struct Options {
  std::string log, out;
  og::GridConfig grid;           // resolution, max_range, prob_miss, traversal from the table
  double no_return_free = -1.0;  // [m]; < 0: the max range
  double no_return_range = 0.0;  // [m]; 0: detected per log
};

const char* kAbout =
    "Maps a CARMEN log whose laser poses are known (SLAM-corrected logs; .log/.clf, plain, .gz or\n"
    ".bz2, FLASER / ROBOTLASER1 lines) into an occupancy grid. Writes MAP.yaml + MAP.pgm (ROS\n"
    "map_server, trinary; MAP = --out without .yaml), MAP.png (cropped to the mapped area and\n"
    "the trajectory + 1 m) and MAP.tum (the laser poses). The no-return code used is printed: the\n"
    "--no-return-range given, else readings >= 81.8 m, else a peak of readings at the top of the\n"
    "range, else PARAM laser_front_laser_max_range / robot_front_laser_max. --prob-miss 0.46 "
    "keeps\n"
    "walls where the scans saw them, for maps meant for localization\n"
    "(core/particle_filter/README.md). Exit status: 0 ok, 1 bad input or output, 2 usage error.";

}  // namespace

int main(int argc, char** argv) {
  Options o;
  sextant::io::ParamTable p;
  p.add("log", "CARMEN log (required)", &o.log);
  p.add("out", "output map YAML (required); its folder is made", &o.out);
  p.add("resolution", "cell side [m]", &o.grid.resolution, 0.001, 10.0);
  p.add("max_range", "beams longer than this: free up to it, no endpoint [m]", &o.grid.max_range,
        0.01, 1000.0);
  p.add_choice("traversal",
               "ray tracing: bresenham4 (4-connected, integer), bresenham (8-connected) or dda "
               "(exact); bresenham4 and dda are OctoMap-consistent rays",
               &o.grid.traversal,
               {{"bresenham4", og::RayTraversal::kBresenham4},
                {"bresenham", og::RayTraversal::kBresenham},
                {"dda", og::RayTraversal::kExactDda}});
  p.add("no_return_free",
        "no-return readings mark free up to this [m]; 0 ignores them; < 0: up "
        "to --max-range",
        &o.no_return_free, -1.0, 1000.0);
  p.add("no_return_range", "readings >= this are no return [m]; 0: detected per log (see above)",
        &o.no_return_range, 0.0, 1e6);
  p.add("prob_miss", "miss probability of the inverse sensor model, in (0, 0.5)", &o.grid.prob_miss,
        0.0, 0.5);
  sextant::io::parse_command_line_or_exit(p, argc, argv, "sextant-map-from-carmen", kAbout);
  if (o.log.empty() || o.out.empty()) {
    std::fprintf(stderr,
                 "sextant-map-from-carmen: command line: --log and --out are required (see "
                 "--help)\n");
    return 2;
  }
  og::GridConfig& cfg = o.grid;
  cfg.no_return_free_range = o.no_return_free < 0.0 ? cfg.max_range : o.no_return_free;
  {
    // The extent comes from the log; the rest of the configuration is checked before reading it.
    og::GridConfig check = cfg;
    check.width = check.height = check.max_beams = 1;
    if (const std::string e = check.validate(); !e.empty()) {
      std::fprintf(stderr, "sextant-map-from-carmen: command line: %s\n", e.c_str());
      return 2;
    }
  }
  const std::string& log_path = o.log;
  const std::string& out_yaml = o.out;
  std::optional<double> no_return_range;
  if (o.no_return_range > 0.0) no_return_range = o.no_return_range;

  // The output folder is made (or refused) before the work, not after it.
  const std::filesystem::path yaml(out_yaml);
  if (yaml.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(yaml.parent_path(), ec);
    if (ec || !std::filesystem::is_directory(yaml.parent_path())) {
      std::fprintf(stderr, "error: --out %s: cannot create the folder %s: %s\n", out_yaml.c_str(),
                   yaml.parent_path().c_str(), ec ? ec.message().c_str() : "not a directory");
      return 1;
    }
  }

  ds::CarmenLog log;
  if (const std::string e =
          ds::read_carmen_log(log_path, log, ds::ReadPolicy::kLenient, no_return_range);
      !e.empty()) {
    std::fprintf(stderr, "error: %s\n", e.c_str());
    return 1;
  }
  if (log.stats.skipped_lines > 0)
    std::fprintf(
        stderr, "warning: %s: %zu malformed lines skipped (first: %s)\n", log_path.c_str(),
        log.stats.skipped_lines,
        log.stats.first_errors.empty() ? "?" : log.stats.first_errors.front().to_string().c_str());
  if (log.front_scans.empty()) {
    std::fprintf(stderr, "error: %s: no laser scans\n", log_path.c_str());
    return 1;
  }
  std::fprintf(stderr, "%s: %s\n", log_path.c_str(), log.no_return.describe().c_str());
  if (const std::string w = ds::scan_stamp_problem(log.front_scans, log.front_lines, log_path);
      !w.empty())
    std::fprintf(stderr,
                 "warning: %s; the map does not need them, but the times in the .tum trajectory "
                 "are unusable\n",
                 w.c_str());

  // Extent: laser poses' bounding box plus the max range, on resolution multiples.
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  std::size_t max_beams = 0;
  for (const auto& s : log.front_scans) {
    x0 = std::min(x0, s.laser_pose.x);
    x1 = std::max(x1, s.laser_pose.x);
    y0 = std::min(y0, s.laser_pose.y);
    y1 = std::max(y1, s.laser_pose.y);
    max_beams = std::max(max_beams, s.ranges.size());
  }
  const double margin = cfg.max_range + cfg.resolution;
  cfg.origin_x = std::floor((x0 - margin) / cfg.resolution) * cfg.resolution;
  cfg.origin_y = std::floor((y0 - margin) / cfg.resolution) * cfg.resolution;
  cfg.width = static_cast<int>(std::ceil((x1 + margin - cfg.origin_x) / cfg.resolution));
  cfg.height = static_cast<int>(std::ceil((y1 + margin - cfg.origin_y) / cfg.resolution));
  cfg.max_beams = static_cast<int>(std::max<std::size_t>(max_beams, 1));
  if (const std::string e = cfg.validate(); !e.empty()) {
    std::fprintf(stderr, "error: grid config: %s\n", e.c_str());
    return 1;
  }

  og::OccupancyGrid grid(cfg);
  // On a terminal the progress line is rewritten in place; otherwise one line per report.
  const bool tty = isatty(STDERR_FILENO) == 1;
  std::vector<sextant::map_tools::TumPose> traj;
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t k = 0;
  for (const auto& s : log.front_scans) {
    og::ScanView v;
    v.ranges = s.ranges;
    v.angle_min = static_cast<float>(s.angle_min);
    v.angle_increment = static_cast<float>(s.angle_increment);
    v.range_max = static_cast<float>(s.max_range);
    (void)grid.insert_scan({s.laser_pose.x, s.laser_pose.y, s.laser_pose.theta}, v);
    sextant::map_tools::TumPose p;
    p.t = s.stamp.ipc_timestamp;
    p.x = s.laser_pose.x;
    p.y = s.laser_pose.y;
    p.qz = std::sin(0.5 * s.laser_pose.theta);
    p.qw = std::cos(0.5 * s.laser_pose.theta);
    traj.push_back(p);
    if (++k % 500 == 0)
      std::fprintf(stderr, tty ? "\rscan %zu/%zu" : "scan %zu/%zu\n", k, log.front_scans.size());
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, tty ? "\r%zu scans in %.3f s\n" : "%zu scans in %.3f s\n", k, secs);

  sextant::map_io::GridMap map;
  map.resolution = cfg.resolution;
  map.origin_x = cfg.origin_x;
  map.origin_y = cfg.origin_y;
  map.resize(cfg.width, cfg.height);
  if (!grid.export_occupancy(map.cells)) {
    std::fprintf(stderr, "error: export failed\n");
    return 1;
  }
  if (const std::string e = sextant::map_io::write_ros_map(yaml, map); !e.empty()) {
    std::fprintf(stderr, "error: %s\n", e.c_str());
    return 1;
  }
  std::filesystem::path png = yaml;
  png.replace_extension(".png");
  // The picture is cropped to the mapped area and trajectory + 1 m (the YAML keeps the canvas).
  const sextant::map_io::GridMap shown = sextant::map_io::crop_map(
      map, sextant::map_io::known_cells_box(map, sextant::map_tools::planar_positions(traj), 1.0));
  cv::Mat picture = sextant::map_picture::map_bgr(shown);
  sextant::map_picture::annotate(picture, shown.resolution,
                                 sextant::map_picture::map_cell_legend());
  if (const std::string e = sextant::map_picture::write_png(png, picture); !e.empty()) {
    std::fprintf(stderr, "error: %s\n", e.c_str());
    return 1;
  }
  std::filesystem::path tum = yaml;
  tum.replace_extension(".tum");
  if (const std::string e = sextant::map_tools::write_tum(tum, traj); !e.empty()) {
    std::fprintf(stderr, "error: %s\n", e.c_str());
    return 1;
  }
  const og::GridTotals& t = grid.totals();
  std::printf(
      "%s: %zu scans, %d x %d cells at %.3f m, %llu cell visits (%.0f M/s), rejected %llu,"
      " invalid beams %llu, clipped beams %llu -> %s, %s, %s\n",
      log_path.c_str(), k, cfg.width, cfg.height, cfg.resolution,
      static_cast<unsigned long long>(t.cells_traversed), t.cells_traversed / secs / 1e6,
      static_cast<unsigned long long>(t.scans_rejected),
      static_cast<unsigned long long>(t.beams_invalid),
      static_cast<unsigned long long>(t.beams_clipped), yaml.c_str(), png.c_str(), tum.c_str());
  return 0;
}
