// sextant-lidar3d-odometry-eval: simulates 3D lidar sweeps in an OctoMap world along a path
// (tools/lidar3d_simulator, the same ray-caster as sextant-lidar3d-sim), runs 3D lidar
// odometry (core/lidar_odometry) on them with the constant-velocity prediction, and reports
// the drift against the simulated ground truth: end-point error per 100 m of path and the
// mean relative translation / rotation error over fixed-length segments (KITTI metric).
#include <octomap/OcTree.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "segment_errors.hpp"
#include "sextant/lidar3d_simulator/lidar3d_simulator.hpp"
#include "sextant/lidar_odometry/lidar_odometry.hpp"

namespace {

// Along the main corridor of geb079.bt (the simulator's default path): 32 m in free space.
// No U-turns: poses_along_path turns the yaw in one step at a waypoint, and a 180 deg jump
// between sweeps is beyond any constant-velocity prediction.
constexpr const char* kDefaultPath = "-5.0,-0.75,1.0;27.0,-0.75,1.0";

constexpr const char* kHelp = R"(usage: sextant-lidar3d-odometry-eval --world FILE.bt [options]

Ray-casts 3D lidar sweeps in the OctoMap world along a path (sensor yaw along the direction
of travel), runs 3D scan-to-map lidar odometry on them (constant-velocity prediction, no
odometry input) and prints the drift against the ground-truth poses: the end-point error per
100 m of path, and the mean relative error over segments of the given lengths, in %% of the
segment length and deg per 100 m (the KITTI odometry metric).

options (defaults in brackets):
  --world FILE          OctoMap .bt world, e.g. ../shared/data/octomap/geb079.bt (required)
  --path X,Y,Z;...      waypoints [m] [%s]
  --spacing M           distance between sweeps along the path [m] [0.1: 1 m/s at 10 Hz]
  --rings N             [16]    --beams N   beams per ring [900]   (VLP-16 like)
  --lidar-range M       simulated max range [m] [30]
  --noise M             simulated range noise std dev [m] [0.02: VLP-16 datasheet accuracy 3 cm]
  --seed N              noise seed [1]
  --voxel V             odometry map voxel [m] [0.25]
  --points-per-voxel N  [5]
  --max-voxels N        [150000]
  --map-radius R        [30]
  --method point|plane  ICP residual [point]
  --segments L1,...     segment lengths [m] [10,30]
  --help
Exit status: 0 ok, 1 bad input.
)";

int bad(const std::string& what) {
  std::fprintf(stderr, "sextant-lidar3d-odometry-eval: %s (see --help)\n", what.c_str());
  return 1;
}

bool number(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0';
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
  namespace lo = sextant::lidar_odometry;
  namespace sim = sextant::lidar3d_simulator;
  lo::LidarOdometryConfig cfg;
  cfg.max_scan_points = 32768;  // 16 x 900 rays
  cfg.voxel_size = 0.25;
  cfg.max_voxels = 150000;
  cfg.max_range = 30.0;
  cfg.source_voxel_ratio = 1.5;  // KISS-ICP's value for sweeps (the core's 2D default is 0.5)
  cfg.local_map_radius = 30.0;
  sim::LidarConfig lidar_cfg;
  lidar_cfg.range_noise_sigma = 0.02;
  std::string world_path, path_text = kDefaultPath;
  double spacing = 0.1;
  std::vector<double> lengths = {10.0, 30.0};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    double v = 0.0;
    auto val = [&]() { return i + 1 < argc && number(argv[++i], v); };
    if (a == "--help" || a == "-h") {
      std::printf(kHelp, kDefaultPath);
      return 0;
    } else if (a == "--world" && i + 1 < argc) {
      world_path = argv[++i];
    } else if (a == "--path" && i + 1 < argc) {
      path_text = argv[++i];
    } else if (a == "--spacing") {
      if (!val() || !(v > 0)) return bad("--spacing needs a number > 0");
      spacing = v;
    } else if (a == "--rings") {
      if (!val()) return bad("--rings needs a number");
      lidar_cfg.rings = static_cast<int>(v);
    } else if (a == "--beams") {
      if (!val()) return bad("--beams needs a number");
      lidar_cfg.beams_per_ring = static_cast<int>(v);
    } else if (a == "--lidar-range") {
      if (!val()) return bad("--lidar-range needs a number");
      lidar_cfg.max_range = v;
    } else if (a == "--noise") {
      if (!val()) return bad("--noise needs a number");
      lidar_cfg.range_noise_sigma = v;
    } else if (a == "--seed") {
      if (!val() || v < 0) return bad("--seed needs a number >= 0");
      lidar_cfg.seed = static_cast<std::uint64_t>(v);
    } else if (a == "--voxel") {
      if (!val()) return bad("--voxel needs a number");
      cfg.voxel_size = v;
    } else if (a == "--points-per-voxel") {
      if (!val() || v < 1) return bad("--points-per-voxel needs a number >= 1");
      cfg.max_points_per_voxel = static_cast<std::size_t>(v);
    } else if (a == "--max-voxels") {
      if (!val() || v < 1) return bad("--max-voxels needs a number >= 1");
      cfg.max_voxels = static_cast<std::size_t>(v);
    } else if (a == "--map-radius") {
      if (!val()) return bad("--map-radius needs a number");
      cfg.local_map_radius = v;
    } else if (a == "--method" && i + 1 < argc) {
      const std::string m = argv[++i];
      if (m != "point" && m != "plane") return bad("--method must be point or plane");
      cfg.method = m == "point" ? sextant::icp::IcpMethod::kPointToPoint
                                : sextant::icp::IcpMethod::kPointToPlane;
    } else if (a == "--segments" && i + 1 < argc) {
      lengths.clear();
      std::stringstream ss(argv[++i]);
      std::string tok;
      while (std::getline(ss, tok, ',')) {
        if (!number(tok.c_str(), v) || v <= 0)
          return bad("--segments: '" + tok + "' is not a positive number");
        lengths.push_back(v);
      }
    } else {
      return bad("unknown option or missing value: " + a);
    }
  }
  if (world_path.empty()) return bad("--world is required");
  if (auto e = cfg.validate(); !e.empty()) return bad("config: " + e);
  if (auto e = lidar_cfg.validate(); !e.empty()) return bad("lidar: " + e);
  std::vector<Eigen::Vector3d> waypoints;
  std::string err;
  if (!parse_path(path_text, waypoints, err)) return bad(err);
  if (!std::filesystem::exists(world_path)) return bad(world_path + ": no such file");
  octomap::OcTree world(0.1);
  if (!world.readBinary(world_path)) return bad(world_path + ": not a binary OcTree (.bt)");

  double length = 0.0;
  for (std::size_t i = 1; i < waypoints.size(); ++i)
    length += (waypoints[i] - waypoints[i - 1]).norm();
  const int n_poses = std::max(2, static_cast<int>(std::lround(length / spacing)) + 1);
  const auto path = sim::poses_along_path(waypoints, n_poses, 0, 100000);
  sim::Lidar3dSimulator lidar(world, lidar_cfg);
  lo::LidarOdometry<3> odom(cfg);
  std::vector<Eigen::Vector3f> raw;
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(static_cast<std::size_t>(lidar_cfg.rings * lidar_cfg.beams_per_ring));
  std::vector<Eigen::Isometry3d> truth, estimate;
  const Eigen::Isometry3d origin = to_iso(path.front());
  double cpu_s = 0.0, path_length = 0.0;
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
    if ((k + 1) % 50 == 0 || k + 1 == path.size())
      std::fprintf(stderr, "\r  sweep %zu / %zu (%zu points, map %zu)", k + 1, path.size(),
                   pts.size(), r.map_points);
  }
  std::fprintf(stderr, "\n");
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
