// sextant-map-from-carmen: builds a 2D occupancy grid from a CARMEN log with known laser poses
// (e.g. ../shared/data/radish/intel-corrected.log.gz) using sextant::occupancy_grid, and writes
// ROS map_server PGM+YAML, a PNG render and the laser trajectory as TUM.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sextant/datasets/carmen_reader.hpp>
#include <sextant/io/map_crop.hpp>
#include <sextant/io/ros_map.hpp>
#include <sextant/map_picture/map_picture.hpp>
#include <string>
#include <system_error>
#include <vector>

#include "sextant/map_tools/tum_trajectory.hpp"
#include "sextant/occupancy_grid/occupancy_grid.hpp"

namespace og = sextant::occupancy_grid;
namespace ds = sextant::datasets;

namespace {
void usage(std::FILE* f) {
  std::fprintf(
      f,
      "Usage: sextant-map-from-carmen --log LOG --out MAP.yaml [options]\n"
      "Maps a CARMEN log whose laser poses are known (SLAM-corrected logs) into an occupancy "
      "grid.\n"
      "Writes MAP.yaml + MAP.pgm (ROS map_server, trinary), MAP.png and MAP.tum (laser poses).\n"
      "  --log FILE          CARMEN .log/.clf, plain/.gz/.bz2 (FLASER / ROBOTLASER1)\n"
      "  --out FILE.yaml     output map YAML\n"
      "  --resolution M      cell size (default 0.05)\n"
      "  --max-range M       beams longer than this: free up to it, no endpoint (default 30)\n"
      "  --traversal T       bresenham4 (default, 4-connected integer), bresenham (8-connected)\n"
      "                      or dda (exact); bresenham4 and dda are OctoMap-consistent rays\n"
      "  --no-return-free M  no-return readings mark free up to M; 0 ignores them\n"
      "                      (default: the max range)\n"
      "  --no-return-range M readings >= M are no return (default: detected per log and printed:\n"
      "                      readings >= 81.8 m, else a peak of readings at the top of the range,\n"
      "                      else PARAM laser_front_laser_max_range / robot_front_laser_max)\n"
      "  --prob-miss P       miss probability of the inverse sensor model, in (0, 0.5)\n"
      "                      (default 0.4, octomap_server's; 0.46 keeps walls where the scans saw\n"
      "                      them, for maps meant for localization: "
      "core/particle_filter/README.md)\n"
      "  --help\n");
}
}  // namespace

int main(int argc, char** argv) {
  std::string log_path, out_yaml, traversal = "bresenham4";
  og::GridConfig cfg;
  bool no_return_set = false;
  std::optional<double> no_return_range;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "error: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    auto number = [&]() -> double {
      const std::string v = value();
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0') {
        std::fprintf(stderr, "error: %s: not a number '%s'\n", a.c_str(), v.c_str());
        std::exit(2);
      }
      return d;
    };
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--log")
      log_path = value();
    else if (a == "--out")
      out_yaml = value();
    else if (a == "--resolution")
      cfg.resolution = number();
    else if (a == "--max-range")
      cfg.max_range = number();
    else if (a == "--traversal")
      traversal = value();
    else if (a == "--no-return-free") {
      cfg.no_return_free_range = number();
      no_return_set = true;
    } else if (a == "--no-return-range") {
      no_return_range = number();
      if (!(*no_return_range > 0.0) || !std::isfinite(*no_return_range)) {
        std::fprintf(stderr, "error: --no-return-range: must be a finite number > 0\n");
        return 2;
      }
    } else if (a == "--prob-miss")
      cfg.prob_miss = number();  // range checked by cfg.validate() below
    else {
      std::fprintf(stderr, "error: unknown option '%s' (see --help)\n", a.c_str());
      return 2;
    }
  }
  if (log_path.empty() || out_yaml.empty()) {
    std::fprintf(stderr, "error: --log and --out are required (see --help)\n");
    return 2;
  }
  if (!no_return_set) cfg.no_return_free_range = cfg.max_range;
  if (traversal == "dda")
    cfg.traversal = og::RayTraversal::kExactDda;
  else if (traversal == "bresenham4")
    cfg.traversal = og::RayTraversal::kBresenham4;
  else if (traversal != "bresenham") {
    std::fprintf(stderr, "error: --traversal: want bresenham, bresenham4 or dda, got '%s'\n",
                 traversal.c_str());
    return 2;
  }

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
