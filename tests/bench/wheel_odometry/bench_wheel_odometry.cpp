// WheelOdometry::step_ticks per tick message (budget: 1 us), wheels only and with a gyro sample
// before each tick (add_gyro + step_ticks). Run:
// build/tests/bench/wheel_odometry/bench_wheel_odometry
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <vector>

#include "sextant/wheel_odometry/wheel_odometry.hpp"

namespace wo = sextant::wheel_odometry;

namespace {

struct Tick {
  std::int64_t left, right;
  double gyro;
};

// 50 Hz ticks of a base driving random arcs at ~0.5 m/s (2000 counts/rev, r = 77 mm).
std::vector<Tick> make_ticks(int n) {
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<int> d(35, 50);
  std::normal_distribution<double> g(0.1, 0.05);
  std::vector<Tick> ticks(static_cast<std::size_t>(n));
  std::int64_t l = 0, r = 0;
  for (auto& t : ticks) {
    l += d(rng);
    r += d(rng);
    t = {l, r, g(rng)};
  }
  return ticks;
}

void BM_StepTicks(benchmark::State& state) {
  const bool with_gyro = state.range(0) != 0;
  const auto ticks = make_ticks(1 << 16);
  wo::WheelOdometry odo{wo::WheelOdometryConfig{}};
  std::size_t i = 0;
  std::int64_t t = 0, offset_l = 0, offset_r = 0;
  for (auto _ : state) {
    if (i == ticks.size()) {  // keep the counters increasing
      offset_l += ticks.back().left;
      offset_r += ticks.back().right;
      i = 0;
    }
    const Tick& k = ticks[i++];
    t += 20'000;
    if (with_gyro) benchmark::DoNotOptimize(odo.add_gyro(t, k.gyro));
    benchmark::DoNotOptimize(odo.step_ticks(t, k.left + offset_l, k.right + offset_r, 32));
  }
  benchmark::DoNotOptimize(odo.state());
  state.counters["rejected"] = static_cast<double>(odo.counters().rejected());
  state.counters["with_gyro"] = static_cast<double>(odo.counters().steps_with_gyro);
}
BENCHMARK(BM_StepTicks)->Arg(0)->Arg(1)->ArgName("gyro");

}  // namespace

BENCHMARK_MAIN();
