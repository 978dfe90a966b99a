// 3D insertion of simulated building scans (16-ring lidar ray-cast in geb079.bt along the main
// corridor) vs graph2tree on the same scan graph and settings, plus OctoMap's insertPointCloud
// in-process. Prints time ratios and the agreement of our trees with graph2tree's.
// Settings: resolution 0.1 m, max range 20 m, octomap_server sensor model (graph2tree -res 0.1
// -m 20 -clamping 0.12 0.97 -sensor 0.4 0.7). Data: ../shared/data/octomap/geb079.bt (OctoMap,
// BSD). Environment: SEXTANT_BENCH_SWEEPS (default 10) sweeps.
#include <benchmark/benchmark.h>
#include <octomap/octomap.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "sextant/lidar3d_simulator/lidar3d_simulator.hpp"
#include "sextant/map_tools/octree_compare.hpp"
#include "sextant/octree_mapping/octree_mapper.hpp"

namespace sim = sextant::lidar3d_simulator;
namespace om = sextant::octree_mapping;

namespace {

constexpr double kRes = 0.1;
constexpr double kMaxRange = 20.0;

struct Data {
  std::string error;
  std::string dir, graph, g2t_bt;
  std::vector<std::vector<Eigen::Vector3f>> points;  // as read back from the graph
  std::vector<om::Pose3> poses;
  std::vector<octomap::Pointcloud> world_clouds;  // transformed like graph2tree does
  std::vector<octomap::point3d> origins;
  std::size_t npoints = 0;
};

const Data& data() {
  static const Data d = [] {
    Data out;
    const std::string world_path = std::string(SEXTANT_SHARED_DATA_DIR) + "/octomap/geb079.bt";
    if (!std::filesystem::exists(world_path)) {
      out.error = "missing " + world_path;
      return out;
    }
    octomap::OcTree world(0.1);
    if (!world.readBinary(world_path)) {
      out.error = "cannot read " + world_path;
      return out;
    }
    const char* env = std::getenv("SEXTANT_BENCH_SWEEPS");
    const int sweeps = env ? std::max(1, std::atoi(env)) : 10;
    sim::LidarConfig lc;  // VLP-16-like: 16 rings x 900 beams, +-15 deg
    lc.max_range = 30.0;
    sim::Lidar3dSimulator lidar(world, lc);
    const auto poses =
        sim::poses_along_path({{-5.0, -0.75, 1.0}, {27.0, -0.75, 1.0}}, sweeps, 0, 100000);
    std::vector<std::vector<Eigen::Vector3f>> scans(poses.size());
    for (std::size_t k = 0; k < poses.size(); ++k) (void)lidar.scan(poses[k], scans[k]);
    out.dir = (std::filesystem::temp_directory_path() / "sextant-mapper-bench").string();
    std::filesystem::create_directories(out.dir);
    out.graph = out.dir + "/geb079_sim.graph";
    out.g2t_bt = out.dir + "/geb079_g2t.bt";
    out.error = sim::write_scan_graph(out.graph, poses, scans);
    if (!out.error.empty()) return out;
    octomap::ScanGraph graph;
    if (!graph.readBinary(out.graph)) {
      out.error = "cannot read back " + out.graph;
      return out;
    }
    for (auto it = graph.begin(); it != graph.end(); ++it) {
      std::vector<Eigen::Vector3f> pts;
      for (size_t i = 0; i < (*it)->scan->size(); ++i) {
        const octomap::point3d& p = (*(*it)->scan)[i];
        pts.emplace_back(p.x(), p.y(), p.z());
      }
      out.npoints += pts.size();
      out.points.push_back(std::move(pts));
      const octomath::Pose6D frame = (*it)->pose;
      om::Pose3 p3;
      p3.position = Eigen::Vector3d(frame.x(), frame.y(), frame.z());
      p3.orientation =
          Eigen::Quaterniond(frame.rot().u(), frame.rot().x(), frame.rot().y(), frame.rot().z());
      out.poses.push_back(p3);
      octomap::Pointcloud pc(*(*it)->scan);
      const octomap::point3d so = frame.inv().transform(frame.trans());
      pc.transform(frame);
      out.world_clouds.push_back(pc);
      out.origins.push_back(frame.transform(so));
    }
    return out;
  }();
  return d;
}

std::unique_ptr<octomap::OcTree>& g2t_tree() {
  static std::unique_ptr<octomap::OcTree> t;
  return t;
}

std::map<std::string, double>& seconds() {
  static std::map<std::string, double> s;
  return s;
}

void BM_Graph2tree(benchmark::State& state) {
  if (!data().error.empty()) {
    state.SkipWithError(data().error.c_str());
    return;
  }
  for (auto _ : state) {
    const std::string log = data().dir + "/g2t.log";
    std::ostringstream cmd;
    cmd << "graph2tree -i " << data().graph << " -o " << data().g2t_bt << " -res " << kRes << " -m "
        << kMaxRange << " -clamping 0.12 0.97 -sensor 0.4 0.7 > " << log << " 2>&1";
    if (std::system(cmd.str().c_str()) != 0) {
      state.SkipWithError("graph2tree failed");
      return;
    }
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::smatch m;
    if (!std::regex_search(text, m, std::regex("time to insert scans: ([0-9.eE+-]+) sec"))) {
      state.SkipWithError("no timing in graph2tree output");
      return;
    }
    const double t = std::stod(m[1]);
    state.SetIterationTime(t);
    seconds()["graph2tree"] = t;
  }
  std::unique_ptr<octomap::AbstractOcTree> full(
      octomap::AbstractOcTree::read(data().g2t_bt + ".ot"));
  g2t_tree().reset(dynamic_cast<octomap::OcTree*>(full.release()));
  state.counters["points"] = static_cast<double>(data().npoints);
}

void BM_OctoMapInsertPointCloud(benchmark::State& state) {
  if (!data().error.empty()) {
    state.SkipWithError(data().error.c_str());
    return;
  }
  for (auto _ : state) {
    octomap::OcTree tree(kRes);
    tree.setProbHit(0.7);
    tree.setProbMiss(0.4);
    tree.setClampingThresMin(0.12);
    tree.setClampingThresMax(0.97);
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < data().world_clouds.size(); ++k)
      tree.insertPointCloud(data().world_clouds[k], data().origins[k], kMaxRange);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.SetIterationTime(t);
    seconds()["octomap"] = t;
  }
}

void run_ours(benchmark::State& state, om::InsertMode mode, const char* name) {
  if (!data().error.empty()) {
    state.SkipWithError(data().error.c_str());
    return;
  }
  om::OctreeConfig c;
  c.resolution = kRes;
  c.max_range = kMaxRange;
  c.mode = mode;
  c.threads = 2;
  std::unique_ptr<om::OctreeMapper> m;
  for (auto _ : state) {
    m = std::make_unique<om::OctreeMapper>(c);
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < data().points.size(); ++k)
      (void)m->insert_cloud(data().points[k], data().poses[k]);
    m->finalize();
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.SetIterationTime(t);
    seconds()[name] = t;
  }
  if (g2t_tree()) {
    const auto cmp = sextant::map_tools::compare_octrees(m->tree(), *g2t_tree());
    state.counters["identical_to_g2t"] = cmp.identical() ? 1.0 : 0.0;
    state.counters["agreement"] = cmp.agreement();
    state.counters["known_voxels"] = static_cast<double>(cmp.known_either());
    std::printf(
        "%s vs graph2tree: identical %s, agreement %.5f of %llu known voxels (only ours %llu, only"
        " graph2tree %llu, state flips %llu, log-odds mismatches %llu)\n",
        name, cmp.identical() ? "yes" : "no", cmp.agreement(),
        static_cast<unsigned long long>(cmp.known_either()),
        static_cast<unsigned long long>(cmp.only_a), static_cast<unsigned long long>(cmp.only_b),
        static_cast<unsigned long long>(cmp.a_free_b_occupied + cmp.a_occupied_b_free),
        static_cast<unsigned long long>(cmp.log_odds_mismatch));
  }
}

void BM_OursExact(benchmark::State& state) { run_ours(state, om::InsertMode::kExact, "exact"); }
void BM_OursFast(benchmark::State& state) { run_ours(state, om::InsertMode::kFast, "fast"); }

BENCHMARK(BM_Graph2tree)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OctoMapInsertPointCloud)
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OursExact)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OursFast)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  const auto& s = seconds();
  auto get = [&](const char* k) {
    auto it = s.find(k);
    return it == s.end() ? 0.0 : it->second;
  };
  const double g = get("graph2tree"), o = get("octomap"), e = get("exact"), f = get("fast");
  if (g > 0.0 && e > 0.0 && f > 0.0)
    std::printf(
        "SUMMARY geb079 sim %zu sweeps, %zu points, res %.2f m, max range %.0f m: graph2tree %.3f "
        "s,"
        " OctoMap in-process %.3f s, ours exact %.3f s (graph2tree/exact = %.2fx), ours fast %.3f s"
        " (graph2tree/fast = %.2fx)\n",
        data().points.size(), data().npoints, kRes, kMaxRange, g, o, e, g / e, f, g / f);
  return 0;
}
