// sextant-lidar3d-sim: ray-casts a simulated 3D lidar inside an OctoMap world along a path and
// writes the sweeps as an LCM event log (sextant::point_cloud_t on POINTS, sextant::pose3d_t
// ground truth on GROUND_TRUTH_3D) and/or OctoMap's scan graph (.graph, read by graph2tree).
#include <lcm/eventlog.h>
#include <octomap/OcTree.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sextant/point_cloud_t.hpp>
#include <sextant/pose3d_t.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sextant/io/params.hpp"
#include "sextant/lidar3d_simulator/lidar3d_simulator.hpp"

namespace sim = sextant::lidar3d_simulator;

namespace {

// The main corridor of Freiburg building 079 at 1.0 m height (every voxel on it free in geb079.bt).
constexpr const char* kDefaultPath = "-5.0,-0.75,1.0;27.0,-0.75,1.0";

constexpr const char* kAbout =
    "Ray-casts a spinning 3D lidar inside an OctoMap world along a path and writes the sweeps\n"
    "as an LCM event log (--lcm: POINTS point_cloud_t, GROUND_TRUTH_3D pose3d_t) and/or\n"
    "OctoMap's scan graph (--graph, read by graph2tree -i FILE). --world is required, and one\n"
    "of --graph, --lcm or --info.\n"
    "Exit status: 0 ok, 1 unreadable world or failed write, 2 bad command line.";

struct Options {
  std::string world, graph, lcm, path = kDefaultPath;
  int poses = 20;
  double rate = 10.0;  // [Hz]
  bool info = false;
  std::int64_t seed = 1;  // copied into lidar.seed (the table has no uint64_t type)
  sim::LidarConfig lidar;
};

void add_params(sextant::io::ParamTable& p, Options& o) {
  p.add("world", "OctoMap .bt/.ot world (e.g. ../shared/data/octomap/geb079.bt)", &o.world);
  p.add("graph", "write OctoMap's scan graph here", &o.graph);
  p.add("lcm", "write the LCM log here", &o.lcm);
  p.add("path", "waypoints X,Y,Z;X,Y,Z;... [m] in the world frame", &o.path);
  p.add("poses", "sweeps along the path", &o.poses, 1, 1000000);
  p.add("rate", "sweep rate for the timestamps [Hz]", &o.rate, 1e-6, 1e6);
  // LidarConfig::validate() runs after parsing too (it also checks vfov_max >= vfov_min).
  p.add("rings", "rings", &o.lidar.rings, 1, 1024);
  p.add("beams", "beams per ring", &o.lidar.beams_per_ring, 1, 100000);
  p.add("vfov_min", "lowest ring elevation [deg]", &o.lidar.vfov_min_deg, -90.0, 90.0);
  p.add("vfov_max", "highest ring elevation [deg]", &o.lidar.vfov_max_deg, -90.0, 90.0);
  p.add("max_range", "max range [m]", &o.lidar.max_range, 1e-3, 1e6);
  p.add("noise", "range noise std dev [m]", &o.lidar.range_noise_sigma, 0.0, 1e3);
  p.add("seed", "noise seed", &o.seed, 0, INT64_MAX);
  p.add("info", "print the world's bounds and exit", &o.info);
}

bool parse_path(const std::string& text, std::vector<Eigen::Vector3d>& out, std::string& err) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ';')) {
    double x, y, z;
    char c1, c2;
    std::stringstream is(item);
    if (!(is >> x >> c1 >> y >> c2 >> z) || c1 != ',' || c2 != ',') {
      err = "--path: bad waypoint '" + item + "' (want X,Y,Z)";
      return false;
    }
    out.emplace_back(x, y, z);
  }
  if (out.empty()) err = "--path: no waypoints";
  return !out.empty();
}

bool write_event(lcm_eventlog_t* log, std::int64_t utime, const char* channel, const void* data,
                 int size) {
  lcm_eventlog_event_t ev{};
  ev.timestamp = utime;
  ev.channellen = static_cast<std::int32_t>(std::strlen(channel));
  ev.channel = const_cast<char*>(channel);
  ev.datalen = size;
  ev.data = const_cast<void*>(data);
  return lcm_eventlog_write_event(log, &ev) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  sextant::io::ParamTable params;
  add_params(params, opt);
  sextant::io::parse_command_line_or_exit(params, argc, argv, "sextant-lidar3d-sim", kAbout);
  const std::string &world_path = opt.world, &graph_path = opt.graph, &lcm_path = opt.lcm,
                    &path_text = opt.path;
  const int poses = opt.poses;
  const double rate = opt.rate;
  const bool info = opt.info;
  opt.lidar.seed = static_cast<std::uint64_t>(opt.seed);
  const sim::LidarConfig& cfg = opt.lidar;
  if (world_path.empty()) {
    std::fprintf(stderr, "error: --world is required (see --help)\n");
    return 2;
  }
  if (!info && graph_path.empty() && lcm_path.empty()) {
    std::fprintf(stderr, "error: give --graph and/or --lcm (see --help)\n");
    return 2;
  }
  if (const std::string e = cfg.validate(); !e.empty()) {
    std::fprintf(stderr, "error: %s\n", e.c_str());
    return 2;
  }
  if (poses < 1 || !(rate > 0.0)) {
    std::fprintf(stderr, "error: --poses must be >= 1 and --rate > 0\n");
    return 2;
  }
  std::vector<Eigen::Vector3d> waypoints;
  std::string err;
  if (!parse_path(path_text, waypoints, err)) {
    std::fprintf(stderr, "error: %s\n", err.c_str());
    return 2;
  }
  if (!std::filesystem::exists(world_path)) {
    std::fprintf(stderr, "error: %s: no such file\n", world_path.c_str());
    return 1;
  }
  std::unique_ptr<octomap::OcTree> world;
  if (world_path.size() > 3 && world_path.substr(world_path.size() - 3) == ".bt") {
    world = std::make_unique<octomap::OcTree>(0.1);
    if (!world->readBinary(world_path)) {
      std::fprintf(stderr, "error: %s: not a binary OcTree\n", world_path.c_str());
      return 1;
    }
  } else {
    std::unique_ptr<octomap::AbstractOcTree> t(octomap::AbstractOcTree::read(world_path));
    world.reset(dynamic_cast<octomap::OcTree*>(t.get()));
    if (!world) {
      std::fprintf(stderr, "error: %s: not an OcTree (.ot)\n", world_path.c_str());
      return 1;
    }
    (void)t.release();
  }
  if (info) {
    double x0, y0, z0, x1, y1, z1;
    world->getMetricMin(x0, y0, z0);
    world->getMetricMax(x1, y1, z1);
    std::printf("%s: resolution %.3f m, %zu nodes, bounds [%.2f %.2f %.2f] .. [%.2f %.2f %.2f]\n",
                world_path.c_str(), world->getResolution(), world->size(), x0, y0, z0, x1, y1, z1);
    for (const auto& w : waypoints) {
      const octomap::OcTreeNode* n = world->search(w.x(), w.y(), w.z());
      std::printf("waypoint (%.2f %.2f %.2f): %s\n", w.x(), w.y(), w.z(),
                  n == nullptr ? "unknown" : (world->isNodeOccupied(n) ? "OCCUPIED" : "free"));
    }
    return 0;
  }

  const std::int64_t dt = static_cast<std::int64_t>(1e6 / rate);
  const std::vector<sim::SimPose> path = sim::poses_along_path(waypoints, poses, 1'000'000, dt);
  sim::Lidar3dSimulator lidar(*world, cfg);
  std::vector<std::vector<Eigen::Vector3f>> scans(path.size());
  lcm_eventlog_t* log = nullptr;
  if (!lcm_path.empty()) {
    log = lcm_eventlog_create(lcm_path.c_str(), "w");
    if (log == nullptr) {
      std::fprintf(stderr, "error: cannot write %s\n", lcm_path.c_str());
      return 1;
    }
  }
  std::size_t total = 0;
  std::vector<std::uint8_t> buf;
  for (std::size_t k = 0; k < path.size(); ++k) {
    const std::size_t n = lidar.scan(path[k], scans[k]);
    total += n;
    std::fprintf(stderr, "\rsweep %zu/%zu: %zu points", k + 1, path.size(), n);
    if (log != nullptr) {
      sextant::pose3d_t pose{};
      pose.utime = path[k].utime;
      pose.frame = "map";
      pose.child_frame = "lidar";
      for (int j = 0; j < 3; ++j) pose.position[j] = path[k].position[j];
      const Eigen::Quaterniond q = path[k].orientation.normalized();
      pose.orientation[0] = q.w();
      pose.orientation[1] = q.x();
      pose.orientation[2] = q.y();
      pose.orientation[3] = q.z();
      buf.resize(static_cast<std::size_t>(pose.getEncodedSize()));
      (void)pose.encode(buf.data(), 0, static_cast<int>(buf.size()));
      bool ok =
          write_event(log, pose.utime, "GROUND_TRUTH_3D", buf.data(), static_cast<int>(buf.size()));
      sextant::point_cloud_t pc{};
      pc.utime = path[k].utime;
      pc.frame = "lidar";
      pc.npoints = static_cast<std::int32_t>(n);
      pc.points.resize(n);
      for (std::size_t i = 0; i < n; ++i)
        pc.points[i] = {scans[k][i].x(), scans[k][i].y(), scans[k][i].z()};
      pc.nintensities = 0;
      buf.resize(static_cast<std::size_t>(pc.getEncodedSize()));
      (void)pc.encode(buf.data(), 0, static_cast<int>(buf.size()));
      ok = ok && write_event(log, pc.utime, "POINTS", buf.data(), static_cast<int>(buf.size()));
      if (!ok) {
        std::fprintf(stderr, "\nerror: writing %s failed\n", lcm_path.c_str());
        return 1;
      }
    }
  }
  std::fprintf(stderr, "\n");
  if (log != nullptr) lcm_eventlog_destroy(log);
  if (!graph_path.empty()) {
    if (const std::string e = sim::write_scan_graph(graph_path, path, scans); !e.empty()) {
      std::fprintf(stderr, "error: %s\n", e.c_str());
      return 1;
    }
  }
  std::printf("%zu sweeps, %zu points%s%s%s%s\n", path.size(), total,
              graph_path.empty() ? "" : ", graph ", graph_path.c_str(),
              lcm_path.empty() ? "" : ", lcm log ", lcm_path.c_str());
  return 0;
}
