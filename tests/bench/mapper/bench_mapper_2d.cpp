// 2D insertion of the 910 Intel corrected scans at 5 cm / 30 m max range:
//   OccupancyGrid (ours) vs OctoMap OcTree::insertPointCloud (z = 0) vs a plain float grid,
// same beams, same run. Prints the time ratios after the benchmarks.
// Data: ../shared/data/radish/intel-corrected.log.gz (Radish repository, CC-BY).
#include <benchmark/benchmark.h>
#include <octomap/octomap.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "../../mapper_common/radish_beams.hpp"
#include "plain_float_grid.hpp"
#include "sextant/occupancy_grid/occupancy_grid.hpp"

namespace og = sextant::occupancy_grid;
namespace mt = sextant::mapper_test;

namespace {

const mt::RadishScans& intel() {
  static const mt::RadishScans data = [] {
    const std::string path =
        std::string(SEXTANT_SHARED_DATA_DIR) + "/radish/intel-corrected.log.gz";
    if (!std::filesystem::exists(path)) return mt::RadishScans{{}, "missing " + path};
    return mt::load_radish(path);
  }();
  return data;
}

bool skip_if_no_data(benchmark::State& state) {
  if (intel().error.empty() && !intel().scans.empty()) return false;
  state.SkipWithError(intel().error.empty() ? "no scans" : intel().error.c_str());
  return true;
}

// Grid sized to Intel's extent (+30 m reach): [-50, 50) m square, 5 cm.
og::GridConfig intel_config() { return og::GridConfig{}; }

// Arg 0: traversal (0 Bresenham, 1 exact DDA, 2 4-connected integer Bresenham); arg 1: once per
// scan (1) or every visit (0); arg 2: threads (GridConfig::threads; used by traversal 2 only).
// Wall-clock time: with threads > 1 the main thread's CPU time misses the helper's work.
void BM_OccupancyGrid_Intel(benchmark::State& state) {
  if (skip_if_no_data(state)) return;
  og::GridConfig cfg = intel_config();
  cfg.traversal = state.range(0) == 0   ? og::RayTraversal::kBresenham
                  : state.range(0) == 1 ? og::RayTraversal::kExactDda
                                        : og::RayTraversal::kBresenham4;
  cfg.update_once_per_scan = state.range(1) != 0;
  cfg.threads = static_cast<int>(state.range(2));
  og::OccupancyGrid grid(cfg);
  std::uint64_t traversed = 0, updated = 0;
  for (auto _ : state) {
    state.PauseTiming();
    grid.clear();
    state.ResumeTiming();
    for (const auto& s : intel().scans) {
      const og::InsertStats st = grid.insert_scan(mt::laser_pose(s), mt::scan_view(s));
      traversed += st.cells_traversed;
      updated += st.cells_updated;
    }
    benchmark::ClobberMemory();
  }
  state.counters["cell_visits/s"] =
      benchmark::Counter(static_cast<double>(traversed), benchmark::Counter::kIsRate);
  state.counters["distinct_updates/s"] =
      benchmark::Counter(static_cast<double>(updated), benchmark::Counter::kIsRate);
  state.counters["visits/log"] =
      static_cast<double>(traversed) / static_cast<double>(state.iterations());
}

void BM_PlainFloatGrid_Intel(benchmark::State& state) {
  if (skip_if_no_data(state)) return;
  sextant::mapper_bench::PlainFloatGrid grid(2000, 2000, 0.05, -50.0, -50.0);
  std::uint64_t updates = 0;
  for (auto _ : state) {
    state.PauseTiming();
    grid.clear();
    state.ResumeTiming();
    for (const auto& s : intel().scans) {
      updates +=
          grid.insert(s.laser_pose.x, s.laser_pose.y, s.laser_pose.theta, s.ranges.data(),
                      static_cast<int>(s.ranges.size()), static_cast<float>(s.angle_min),
                      static_cast<float>(s.angle_increment), static_cast<float>(s.max_range), 30.0);
    }
    benchmark::ClobberMemory();
  }
  state.counters["cell_updates/s"] =
      benchmark::Counter(static_cast<double>(updates), benchmark::Counter::kIsRate);
}

void BM_OctoMap_Intel(benchmark::State& state) {
  if (skip_if_no_data(state)) return;
  octomap::Pointcloud cloud;
  octomap::point3d origin;
  std::size_t leaves = 0;
  for (auto _ : state) {
    octomap::OcTree tree(0.05);
    mt::set_octomap_server_model(tree);
    for (const auto& s : intel().scans) {
      state.PauseTiming();
      mt::to_octomap_cloud(s, cloud, origin);
      state.ResumeTiming();
      tree.insertPointCloud(cloud, origin, 30.0);
    }
    leaves = tree.getNumLeafNodes();
  }
  state.counters["leaves"] = static_cast<double>(leaves);
}

double wall_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The speed ratio to OctoMap, measured so that this VM's drift (the same binary runs up to
// 1.5x slower minutes later) cancels: rounds of [our grid on 2 threads, whole log, 5
// times; the same grid on 1 thread (the default), 5 times; OctoMap, whole log, once], back to back,
// wall-clock time (the 2-thread grid's time is its two threads' elapsed time). Each round's ratio
// is OctoMap over the median of our 5 passes around it; the summary is the median over the rounds.
// OctoMap's clouds are converted before timing, as BM_OctoMap_Intel pauses its timer for the
// conversion.
void BM_InterleavedRatio_Intel(benchmark::State& state) {
  if (skip_if_no_data(state)) return;
  constexpr int kRounds = 5;
  constexpr int kOursPerRound = 5;
  std::vector<octomap::Pointcloud> clouds(intel().scans.size());
  std::vector<octomap::point3d> origins(intel().scans.size());
  for (std::size_t i = 0; i < clouds.size(); ++i)
    mt::to_octomap_cloud(intel().scans[i], clouds[i], origins[i]);
  og::GridConfig two_threads = intel_config();
  two_threads.threads = 2;
  og::GridConfig one_thread = intel_config();
  one_thread.threads = 1;
  og::OccupancyGrid grids[2] = {og::OccupancyGrid(two_threads), og::OccupancyGrid(one_thread)};
  std::vector<double> ratios[2];
  for (auto _ : state) {
    for (int round = 0; round < kRounds; ++round) {
      double m[2] = {0.0, 0.0};
      for (int g = 0; g < 2; ++g) {
        std::vector<double> ours;
        for (int k = 0; k < kOursPerRound; ++k) {
          grids[g].clear();
          const double t0 = wall_ms();
          for (const auto& s : intel().scans)
            benchmark::DoNotOptimize(grids[g].insert_scan(mt::laser_pose(s), mt::scan_view(s)));
          ours.push_back(wall_ms() - t0);
        }
        m[g] = median(ours);
      }
      double octo = 0.0;
      {
        const double t0 = wall_ms();
        octomap::OcTree tree(0.05);
        mt::set_octomap_server_model(tree);
        for (std::size_t i = 0; i < clouds.size(); ++i)
          tree.insertPointCloud(clouds[i], origins[i], 30.0);
        octo = wall_ms() - t0;
      }
      for (int g = 0; g < 2; ++g) ratios[g].push_back(octo / m[g]);
      std::printf(
          "INTERLEAVED round %d: ours on 2 threads median of %d = %.2f ms, 1 thread %.2f ms, "
          "OctoMap %.1f ms -> %.1fx (1 thread, default, %.1fx)\n",
          round + 1, kOursPerRound, m[0], m[1], octo, octo / m[0], octo / m[1]);
    }
  }
  const char* label[2] = {"grid on 2 threads", "grid on 1 thread (default)"};
  for (int g = 0; g < 2; ++g) {
    const auto [lo, hi] = std::minmax_element(ratios[g].begin(), ratios[g].end());
    std::printf(
        "SUMMARY (interleaved, wall) intel 910 scans 5cm 30m, %s vs OctoMap insertPointCloud: "
        "median ratio over %zu rounds %.1fx (min %.1fx, max %.1fx)\n",
        label[g], ratios[g].size(), median(ratios[g]), *lo, *hi);
  }
  state.counters["median_ratio"] = median(ratios[0]);
  state.counters["median_ratio_1thread"] = median(ratios[1]);
}

BENCHMARK(BM_OccupancyGrid_Intel)
    ->ArgNames({"dda", "once", "threads"})
    ->Args({0, 1, 1})
    ->Args({0, 0, 1})
    ->Args({1, 1, 1})
    ->Args({2, 1, 1})
    ->Args({2, 0, 1})
    ->Args({2, 1, 2})
    ->Args({2, 0, 2})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0)
    ->UseRealTime();
BENCHMARK(BM_PlainFloatGrid_Intel)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_OctoMap_Intel)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_InterleavedRatio_Intel)->Unit(benchmark::kMillisecond)->Iterations(1);

// Console output plus a summary: time per whole log and the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (!r.error_occurred && r.iterations > 0) {
        ms_[r.benchmark_name()] = r.GetAdjustedRealTime();  // in the benchmark's unit (ms)
        cpu_ms_[r.benchmark_name()] = r.GetAdjustedCPUTime();
        const auto v = r.counters.find("visits/log");
        if (v != r.counters.end()) visits_[r.benchmark_name()] = v->second.value;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    print(ms_, "wall");
    // On a shared (loaded) machine wall time mostly measures waiting: CPU time too.
    print(cpu_ms_, "cpu");
  }

 private:
  void print(const std::map<std::string, double>& ms, const char* clock) const {
    auto get = [&](const char* prefix) -> double {
      for (const auto& [name, t] : ms)
        if (name.rfind(prefix, 0) == 0) return t;
      return 0.0;
    };
    const double plain = get("BM_PlainFloatGrid_Intel");
    const double octo = get("BM_OctoMap_Intel");
    const char* names[7][2] = {
        {"BM_OccupancyGrid_Intel/dda:2/once:1/threads:2", "bresenham4, once per scan, 2 threads"},
        {"BM_OccupancyGrid_Intel/dda:2/once:1/threads:1",
         "bresenham4, once per scan, 1 thread (DEFAULT)"},
        {"BM_OccupancyGrid_Intel/dda:2/once:0/threads:2", "bresenham4, every visit, 2 threads"},
        {"BM_OccupancyGrid_Intel/dda:2/once:0/threads:1", "bresenham4, every visit, 1 thread"},
        {"BM_OccupancyGrid_Intel/dda:0/once:1/threads:1", "bresenham, once per scan"},
        {"BM_OccupancyGrid_Intel/dda:0/once:0/threads:1", "bresenham, every visit"},
        {"BM_OccupancyGrid_Intel/dda:1/once:1/threads:1", "exact dda, once per scan"}};
    for (const auto& n : names) {
      // The main thread's CPU time leaves out the helper thread's work.
      if (std::string(clock) == "cpu" && std::string(n[0]).find("threads:2") != std::string::npos)
        continue;
      const double ours = get(n[0]);
      double visits = 0.0;
      for (const auto& [name, v] : visits_)
        if (name.rfind(n[0], 0) == 0) visits = v;
      if (ours > 0.0 && octo > 0.0)
        std::printf(
            "SUMMARY (%s) intel 910 scans 5cm 30m, %s: %.2f ms (whole log), %.0f M cell visits/s;"
            " OctoMap %.1f ms -> OctoMap/ours = %.1fx; plain float grid %.2f ms -> plain/ours = "
            "%.2fx\n",
            clock, n[1], ours, visits / (ours * 1e3), octo, octo / ours, plain,
            plain > 0.0 ? plain / ours : 0.0);
    }
  }
  std::map<std::string, double> ms_, cpu_ms_, visits_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
