// sextant-lidar3d-odometry-eval: simulates 3D lidar sweeps in an OctoMap world along a path
// (tools/lidar3d_simulator, the same ray-caster as sextant-lidar3d-sim), runs 3D lidar
// odometry (core/lidar_odometry) on them with the constant-velocity prediction, and reports
// the drift against the simulated ground truth: end-point error per 100 m of path and the
// mean relative translation / rotation error over fixed-length segments (KITTI metric).
#include <octomap/OcTree.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "segment_errors.hpp"
#include "sextant/io/params.hpp"
#include "sextant/lidar3d_simulator/lidar3d_simulator.hpp"
#include "sextant/lidar_odometry/lidar_odometry.hpp"

namespace {

constexpr const char* kProgram = "sextant-lidar3d-odometry-eval";

constexpr const char* kAbout =
    R"(Ray-casts 3D lidar sweeps in the OctoMap world --world (.bt, required) along a path (sensor
yaw along the direction of travel), runs 3D scan-to-map lidar odometry on them (constant-velocity
prediction, no odometry input) and prints the drift against the ground-truth poses: the end-point
error per 100 m of path, and the mean relative error over segments of the given lengths, in % of
the segment length and deg per 100 m (the KITTI odometry metric).
Exit status: 0 ok, 1 bad input (the world file), 2 a command-line error.)";

namespace lo = sextant::lidar_odometry;
namespace sim = sextant::lidar3d_simulator;

// The odometry for VLP-16-like sweeps in a building.
lo::LidarOdometryConfig sweep_odometry() {
  lo::LidarOdometryConfig c;
  c.max_scan_points = 32768;  // 16 x 900 rays
  c.voxel_size = 0.25;
  c.max_voxels = 150000;
  c.max_range = 30.0;
  c.source_voxel_ratio = 1.5;  // KISS-ICP's value for sweeps (the core's 2D default is 0.5)
  c.local_map_radius = 30.0;
  return c;
}

sim::LidarConfig vlp16_lidar() {
  sim::LidarConfig c;
  c.range_noise_sigma = 0.02;  // VLP-16 datasheet accuracy: 3 cm
  return c;
}

struct Options {
  std::string world;
  // Along the main corridor of geb079.bt (the simulator's default path): 32 m in free space.
  // No U-turns: poses_along_path turns the yaw in one step at a waypoint, and a 180 deg jump
  // between sweeps is beyond any constant-velocity prediction.
  std::string path = "-5.0,-0.75,1.0;27.0,-0.75,1.0";
  double spacing = 0.1;  // 1 m/s at 10 Hz
  sim::LidarConfig lidar = vlp16_lidar();
  std::int64_t seed = static_cast<std::int64_t>(sim::LidarConfig{}.seed);
  lo::LidarOdometryConfig odometry = sweep_odometry();
  std::string segments = "10,30";
};

int bad(const std::string& what) {
  std::fprintf(stderr, "%s: %s (see --help)\n", kProgram, what.c_str());
  return 1;
}

int usage_error(const std::string& what) {
  std::fprintf(stderr, "%s: command line: %s (see --help)\n", kProgram, what.c_str());
  return 2;
}

bool parse_path(const std::string& text, std::vector<Eigen::Vector3d>& out, std::string& err) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ';')) {
    Eigen::Vector3d p;
    if (std::sscanf(item.c_str(), "%lf,%lf,%lf", &p.x(), &p.y(), &p.z()) != 3) {
      err = "--path: bad waypoint '" + item + "' (want X,Y,Z)";
      return false;
    }
    out.push_back(p);
  }
  if (out.size() < 2) err = "--path: need at least 2 waypoints";
  return out.size() >= 2;
}

Eigen::Isometry3d to_iso(const sextant::lidar3d_simulator::SimPose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = p.orientation.normalized().toRotationMatrix();
  t.translation() = p.position;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  using sextant::icp::IcpMethod;
  Options o;
  sextant::io::ParamTable table;
  table.add("world", "OctoMap .bt world, e.g. ../shared/data/octomap/geb079.bt (required)",
            &o.world);
  table.add("path", "waypoints X,Y,Z;X,Y,Z;... [m]", &o.path);
  table.add("spacing", "distance between sweeps along the path [m]", &o.spacing, 1e-3, 1e3);
  table.add("rings", "simulated lidar rings", &o.lidar.rings, 1, 1024);
  table.add("beams", "simulated beams per ring", &o.lidar.beams_per_ring, 1, 100000);
  table.add("lidar_range", "simulated max range [m]", &o.lidar.max_range, 1e-3, 1e4);
  table.add("noise", "simulated range noise std dev [m]", &o.lidar.range_noise_sigma, 0.0, 100.0);
  table.add("seed", "noise seed", &o.seed, std::int64_t{0},
            std::numeric_limits<std::int64_t>::max());
  table.add("voxel", "odometry map voxel [m]", &o.odometry.voxel_size, 1e-3, 100.0);
  table.add("points_per_voxel", "points stored per map voxel", &o.odometry.max_points_per_voxel,
            std::size_t{1}, std::size_t{1000});
  table.add("max_voxels", "map capacity in voxels", &o.odometry.max_voxels, std::size_t{1},
            std::size_t{1} << 26);
  table.add("map_radius", "local map radius [m]", &o.odometry.local_map_radius, 0.01, 1e5);
  table.add_choice(
      "method",
      "ICP residual: point (point-to-point), plane (point-to-plane) or auto (the core's "
      "default for 3D)",
      &o.odometry.method,
      {{"auto", std::nullopt},
       {"point", IcpMethod::kPointToPoint},
       {"plane", IcpMethod::kPointToPlane}});
  table.add("segments", "segment lengths L1,L2,... [m]", &o.segments);
  sextant::io::parse_command_line_or_exit(table, argc, argv, kProgram, kAbout);
  if (o.world.empty()) return usage_error("--world is required");
  std::vector<double> lengths;
  if (auto e = sextant::icp_tools::parse_segment_lengths(o.segments, lengths); !e.empty())
    return usage_error("--segments: " + e);
  const lo::LidarOdometryConfig& cfg = o.odometry;
  sim::LidarConfig lidar_cfg = o.lidar;
  lidar_cfg.seed = static_cast<std::uint64_t>(o.seed);
  if (auto e = cfg.validate(); !e.empty()) return usage_error(e);
  if (auto e = lidar_cfg.validate(); !e.empty()) return usage_error("lidar: " + e);
  std::vector<Eigen::Vector3d> waypoints;
  std::string err;
  if (!parse_path(o.path, waypoints, err)) return usage_error(err);
  if (!std::filesystem::exists(o.world)) return bad(o.world + ": no such file");
  octomap::OcTree world(0.1);
  if (!world.readBinary(o.world)) return bad(o.world + ": not a binary OcTree (.bt)");

  double length = 0.0;
  for (std::size_t i = 1; i < waypoints.size(); ++i)
    length += (waypoints[i] - waypoints[i - 1]).norm();
  const int n_poses = std::max(2, static_cast<int>(std::lround(length / o.spacing)) + 1);
  const auto path = sim::poses_along_path(waypoints, n_poses, 0, 100000);
  sim::Lidar3dSimulator lidar(world, lidar_cfg);
  lo::LidarOdometry<3> odom(cfg);
  std::vector<Eigen::Vector3f> raw;
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(static_cast<std::size_t>(lidar_cfg.rings * lidar_cfg.beams_per_ring));
  std::vector<Eigen::Isometry3d> truth, estimate;
  const Eigen::Isometry3d origin = to_iso(path.front());
  double cpu_s = 0.0, path_length = 0.0;
  const bool tty = ::isatty(STDERR_FILENO) == 1;
  for (std::size_t k = 0; k < path.size(); ++k) {
    (void)lidar.scan(path[k], raw);
    pts.clear();
    for (const auto& p : raw) pts.push_back(p.cast<double>());
    const std::clock_t c0 = std::clock();
    const auto r = odom.step(pts);
    cpu_s += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    truth.push_back(to_iso(path[k]));
    estimate.push_back(origin * r.pose);
    if (k > 0) path_length += (truth[k].translation() - truth[k - 1].translation()).norm();
    // Redrawn in place on a terminal; one line per report when stderr is a file or a pipe.
    if ((k + 1) % 50 == 0 || k + 1 == path.size())
      std::fprintf(stderr,
                   tty ? "\r  sweep %zu / %zu (%zu points, map %zu)"
                       : "  sweep %zu / %zu (%zu points, map %zu)\n",
                   k + 1, path.size(), pts.size(), r.map_points);
  }
  if (tty) std::fprintf(stderr, "\n");
  const auto& c = odom.counters();
  std::printf(
      "sweeps %zu registered %zu fallbacks %zu degenerate %zu map_refused %zu, path %.1f m\n",
      c.scans, c.registered, c.fallbacks, c.degenerate, c.map_points_refused, path_length);
  std::printf("cpu per sweep %.1f ms (odometry only, not the ray-casting)\n",
              1e3 * cpu_s / static_cast<double>(path.size()));
  const Eigen::Isometry3d end = truth.back().inverse() * estimate.back();
  const double end_rot = Eigen::AngleAxisd(end.linear()).angle();
  std::printf(
      "end point: %.3f m, %.3f deg after %.1f m -> %.3f m / 100 m (%.2f%%), %.3f deg / 100 m\n",
      end.translation().norm(), end_rot * 180.0 / M_PI, path_length,
      100.0 * end.translation().norm() / path_length,
      100.0 * end.translation().norm() / path_length, 100.0 * end_rot * 180.0 / M_PI / path_length);
  for (double L : lengths) {
    const auto e = sextant::icp_tools::segment_errors(truth, estimate, L);
    std::printf(
        "segment %5.1f m (%zu segments): mean %.4f m (%.3f%%), %.3f deg (%.3f deg / 100 m)\n", L,
        e.segments, e.mean_translation, 100.0 * e.mean_translation / L,
        e.mean_heading * 180.0 / M_PI, 100.0 * e.mean_heading * 180.0 / M_PI / L);
  }
  return 0;
}
