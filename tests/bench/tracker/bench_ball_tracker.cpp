// BallTracker step (predict, gate, update, lifecycle) with the single constant-velocity filter
// vs the two-mode IMM of w2_ball_csv_config(), on the same synthetic 30 Hz sequence (one
// detection per frame, a miss every 9th). No peer library implements an IMM; the ratio printed is
// IMM / single (the price of the second mode), plus a one-step predictive distribution
// (predict_measurement) per frame as the w2 scoring uses it.
#include <benchmark/benchmark.h>

#include <array>
#include <random>
#include <vector>

#include "sextant/kalman/ball_tracker.hpp"
#include "thread_cpu_time.hpp"
#include "w2_ball_csv_config.hpp"

namespace sk = sextant::kalman;

namespace {

constexpr int kFrames = 4096;

std::vector<Eigen::Vector2d> detections() {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> nd;
  std::vector<Eigen::Vector2d> z(kFrames);
  Eigen::Vector2d p(1.5, -0.2), v(-0.8, 0.3);
  for (int i = 0; i < kFrames; ++i) {
    if (i % 600 == 300) v = -v;  // a kick now and then
    p += v / 30.0;
    z[i] = p + Eigen::Vector2d(0.01 * nd(rng), 0.002 * nd(rng));
  }
  return z;
}

// Runs the tracker over the sequence; returns a checksum so nothing is optimised away.
double run(const sk::BallTrackerConfig& cfg, const std::vector<Eigen::Vector2d>& z) {
  sk::BallTracker tr(cfg);
  double sum = 0.0;
  for (int i = 0; i < kFrames; ++i) {
    const std::int64_t t = static_cast<std::int64_t>(i) * 33'333;
    const std::size_t n = (i % 9 == 4) ? 0 : 1;
    (void)tr.step(t, std::span<const Eigen::Vector2d>(&z[i], n));
    sum += tr.filter().state()(0);
  }
  return sum;
}

sk::BallTrackerConfig single_config() {
  sk::BallTrackerConfig c = sk::w2_ball_csv_config();
  c.process_noise = 0.63;  // BallTrackerConfig's single-filter default
  c.manoeuvre_process_noise = c.manoeuvre_position_psd = 0.0;
  return c;
}

void BM_BallTrackerSingle(benchmark::State& state) {
  const auto z = detections();
  const auto cfg = single_config();
  for (auto _ : state) benchmark::DoNotOptimize(run(cfg, z));
  state.SetItemsProcessed(state.iterations() * kFrames);
}
BENCHMARK(BM_BallTrackerSingle)->Unit(benchmark::kMicrosecond);

void BM_BallTrackerImm(benchmark::State& state) {
  const auto z = detections();
  const auto cfg = sk::w2_ball_csv_config();
  for (auto _ : state) benchmark::DoNotOptimize(run(cfg, z));
  state.SetItemsProcessed(state.iterations() * kFrames);
}
BENCHMARK(BM_BallTrackerImm)->Unit(benchmark::kMicrosecond);

// Both in one loop, thread CPU time: ns per frame and the IMM / single ratio.
void BM_BallTrackerImmOverSingle(benchmark::State& state) {
  const auto z = detections();
  const auto single = single_config(), imm = sk::w2_ball_csv_config();
  double t_single = 0.0, t_imm = 0.0;
  for (auto _ : state) {
    double t0 = tracker_bench::thread_cpu_seconds();
    benchmark::DoNotOptimize(run(single, z));
    double t1 = tracker_bench::thread_cpu_seconds();
    benchmark::DoNotOptimize(run(imm, z));
    double t2 = tracker_bench::thread_cpu_seconds();
    t_single += t1 - t0;
    t_imm += t2 - t1;
  }
  const double frames = static_cast<double>(state.iterations()) * kFrames;
  state.counters["single_ns_per_frame"] = 1e9 * t_single / frames;
  state.counters["imm_ns_per_frame"] = 1e9 * t_imm / frames;
  state.counters["imm_over_single"] = t_imm / t_single;
}
BENCHMARK(BM_BallTrackerImmOverSingle)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
