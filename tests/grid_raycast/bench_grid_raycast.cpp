// Ray casting in the simulator's floor plan: sextant::grid_raycast (exact Amanatides-Woo)
// against the usual OpenCV approach (cv::LineIterator, 8-connected Bresenham from the sensor
// cell to the max-range cell), on the same rays in the same process. Prints the time ratio and
// how far each is from the exact range (mean |error|, against a brute-force-free reference:
// the exact caster itself, validated by tests/grid_raycast).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "sextant/grid_raycast/grid_raycaster.hpp"
#include "sextant/sim/floor_plan.hpp"

namespace {

struct Fixture {
  sextant::map_io::GridMap map = sextant::sim::builtin_floor_plan(0.05);
  sextant::grid_raycast::GridView view{map.cells.data(), map.width,    map.height,
                                       map.resolution,   map.origin_x, map.origin_y,
                                       map.origin_yaw};
  cv::Mat mat;                        // the same cells as an OpenCV image (row = grid row)
  std::vector<Eigen::Vector3d> rays;  // x, y, angle, from free cells
  double max_range = 12.0;

  Fixture() {
    mat = cv::Mat(map.height, map.width, CV_8SC1, map.cells.data());
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> ux(0.2, 29.8), uy(0.2, 19.8), ua(-M_PI, M_PI);
    while (rays.size() < 4096) {
      const double x = ux(rng), y = uy(rng);
      const int c = static_cast<int>((x - map.origin_x) / map.resolution),
                r = static_cast<int>((y - map.origin_y) / map.resolution);
      if (map.at(c, r) == 0) rays.emplace_back(x, y, ua(rng));
    }
  }

  // OpenCV Bresenham: first occupied pixel on the discrete line; range to its centre.
  double opencv_cast(const Eigen::Vector3d& ray) const {
    const double res = map.resolution;
    const cv::Point p0(static_cast<int>(std::floor((ray.x() - map.origin_x) / res)),
                       static_cast<int>(std::floor((ray.y() - map.origin_y) / res)));
    const cv::Point p1(static_cast<int>(std::floor(
                           (ray.x() + max_range * std::cos(ray.z()) - map.origin_x) / res)),
                       static_cast<int>(std::floor(
                           (ray.y() + max_range * std::sin(ray.z()) - map.origin_y) / res)));
    cv::LineIterator it(mat, p0, p1, 8);
    for (int i = 0; i < it.count; ++i, ++it) {
      if (*reinterpret_cast<const std::int8_t*>(*it) >= 65) {
        const cv::Point q = it.pos();
        const double dx = map.origin_x + (q.x + 0.5) * res - ray.x(),
                     dy = map.origin_y + (q.y + 0.5) * res - ray.y();
        return std::min(std::hypot(dx, dy), max_range);
      }
    }
    return max_range;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

std::map<std::string, double> g_ns_per_ray;

void BM_SextantExact(benchmark::State& state) {
  Fixture& f = fixture();
  sextant::grid_raycast::GridRaycaster caster;
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& r = f.rays[i++ & 4095];
    benchmark::DoNotOptimize(caster.cast(f.view, r.x(), r.y(), r.z(), f.max_range));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SextantExact);

void BM_OpenCVLineIterator(benchmark::State& state) {
  Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(f.opencv_cast(f.rays[i++ & 4095]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OpenCVLineIterator);

class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      g_ns_per_ray[r.benchmark_name()] = r.GetAdjustedCPUTime();  // CPU: the CI host is shared
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  // Accuracy on the same rays: |range - exact| [m].
  Fixture& f = fixture();
  sextant::grid_raycast::GridRaycaster caster;
  double err = 0, worst = 0;
  for (const auto& r : f.rays) {
    const double e =
        std::abs(f.opencv_cast(r) - caster.cast(f.view, r.x(), r.y(), r.z(), f.max_range).range);
    err += e;
    worst = std::max(worst, e);
  }
  const auto a = g_ns_per_ray.find("BM_SextantExact"),
             b = g_ns_per_ray.find("BM_OpenCVLineIterator");
  if (a != g_ns_per_ray.end() && b != g_ns_per_ray.end())
    std::printf(
        "summary: CPU time sextant exact %.1f ns/ray, OpenCV LineIterator %.1f ns/ray, "
        "OpenCV/sextant ratio %.2f\n",
        a->second, b->second, b->second / a->second);
  std::printf(
      "summary: OpenCV LineIterator vs exact range on %zu rays: mean |error| %.4f m, max %.4f m\n",
      f.rays.size(), err / static_cast<double>(f.rays.size()), worst);
  return 0;
}
