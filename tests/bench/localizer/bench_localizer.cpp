// Update cost of the particle filter vs particles (1k, 5k, 20k, 50k) and beams (60, 180, 360)
// on the Intel Research Lab map (built from intel-corrected.log.gz with the mapper's core) and
// Intel raw scans, next to a straightforward reference MCL on the same data (reference_mcl.hpp).
// Prints, per configuration, the CPU time per update, its share of the Intel scan period and
// the reference/ours ratio. 360 beams: Intel scans have 180, so each gap is filled with the
// mean of its two neighbours (0.5 deg spacing), as a 360-beam scan of the same scene.
// With -DSEXTANT_WITH_MRPT=ON the same scans, map and particle counts also run through MRPT's
// mrpt::slam::CMonteCarloLocalization2D (trajectory_eval/mrpt_localization.hpp: likelihood field,
// Thrun motion model, systematic resampling), and the table adds its CPU time and mrpt/ours.
// The reference MCL is a regression guard for our filter, not a peer.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>

#include "reference_mcl.hpp"
#include "sextant/particle_filter/particle_filter.hpp"
#include "sextant/trajectory_eval/map_from_log.hpp"
#ifdef SEXTANT_WITH_MRPT
#include "sextant/trajectory_eval/mrpt_localization.hpp"
#endif
#include "sextant/trajectory_eval/radish_log.hpp"

namespace pf = sextant::particle_filter;
namespace te = sextant::trajectory_eval;

namespace {

struct ScanSeq {
  std::vector<std::vector<float>> ranges;  // per scan, 180 or 360 beams
  std::vector<pf::Pose2> odom;
  double angle_min = -M_PI / 2, angle_inc = M_PI / 180;
};

struct Data {
  bool ok = false;
  std::string error;
  te::RadishRun run;
  sextant::map_io::GridMap map;
  pf::Pose2 start;
  ScanSeq s180, s360;
  double scan_period = 0.0;  // [s]
};

const Data& data() {
  static const Data d = [] {
    Data out;
    const std::string dir = SEXTANT_SHARED_DATA_DIR "/radish/";
    out.error = te::load_radish_run(dir + "intel.clf.bz2", dir + "intel-corrected.log.gz", out.run);
    if (!out.error.empty()) return out;
    out.error = te::build_map_from_scans(out.run.corrected.front_scans, {}, out.map);
    if (!out.error.empty()) return out;
    const auto& scans = out.run.raw.front_scans;
    out.scan_period = static_cast<double>(scans.back().stamp.utime - scans.front().stamp.utime) *
                      1e-6 / static_cast<double>(scans.size() - 1);
    // 400 consecutive scans from the first matched one onwards.
    std::size_t first = 0;
    while (!out.run.reference[first]) ++first;
    out.start = *out.run.reference[first];
    for (std::size_t i = first; i < std::min(scans.size(), first + 400); ++i) {
      const auto& s = scans[i];
      out.s180.ranges.push_back(s.ranges);
      std::vector<float> r360;
      for (std::size_t b = 0; b < s.ranges.size(); ++b) {
        r360.push_back(s.ranges[b]);
        const float next = b + 1 < s.ranges.size() ? s.ranges[b + 1] : s.ranges[b];
        r360.push_back(0.5f * (s.ranges[b] + next));
      }
      out.s360.ranges.push_back(std::move(r360));
      out.s180.odom.push_back({s.robot_pose.x, s.robot_pose.y, s.robot_pose.theta});
    }
    out.s360.odom = out.s180.odom;
    out.s360.angle_inc = M_PI / 360;
    out.ok = true;
    return out;
  }();
  return d;
}

pf::GridView view(const Data& d) {
  return {d.map.width,    d.map.height,   d.map.resolution,
          d.map.origin_x, d.map.origin_y, d.map.cells.data()};
}

// refine_beams: 0 for the table against the reference MCL (which has no refinement of the
// published pose); BM_RefinedUpdate below adds the core's default refinement.
void particle_filter_update(benchmark::State& state, int refine_beams) {
  const Data& d = data();
  if (!d.ok) {
    state.SkipWithError(("missing data: " + d.error).c_str());
    return;
  }
  const int n = static_cast<int>(state.range(0)), beams = static_cast<int>(state.range(1));
  const ScanSeq& seq = beams > 180 ? d.s360 : d.s180;
  pf::ParticleFilterConfig c;
  c.max_particles = n;
  c.min_particles = n;
  c.kld_sampling = false;  // the particle count under test stays fixed
  c.max_beams = beams;
  c.update_min_d = 0.0;
  c.update_min_a = 0.0;
  c.max_scan_ranges = 400;
  c.refine_beams = refine_beams;
  pf::ParticleFilter f(c, view(d));
  f.init_gaussian(d.start, Eigen::Vector3d(0.01, 0.01, 0.001).asDiagonal());
  std::int64_t utime = 1'000'000;
  std::size_t k = 0;
  // Odometry keeps increasing across cycles of the 400 scans: each cycle is re-based on the last
  // pose.
  pf::Pose2 base_odom = seq.odom[0], offset = seq.odom[0];
  f.add_odometry(utime, offset);
  for (auto _ : state) {
    k = (k + 1) % seq.ranges.size();
    if (k == 0) base_odom = seq.odom[0];
    const pf::Pose2 o = pf::compose(offset, pf::between(base_odom, seq.odom[k]));
    if (k + 1 == seq.ranges.size()) {
      offset = o;
    }
    utime += 200'000;
    f.add_odometry(utime, o);
    const pf::ScanView v{utime,
                         static_cast<float>(seq.angle_min),
                         static_cast<float>(seq.angle_inc),
                         0.0f,
                         81.8f,
                         seq.ranges[k]};
    benchmark::DoNotOptimize(f.update(v));
  }
}

void BM_ParticleFilterUpdate(benchmark::State& state) { particle_filter_update(state, 0); }
// Named apart so the ratio table below does not pick it up.
void BM_RefinedUpdate(benchmark::State& state) {
  particle_filter_update(state, pf::ParticleFilterConfig{}.refine_beams);
}

void BM_ReferenceMclUpdate(benchmark::State& state) {
  const Data& d = data();
  if (!d.ok) {
    state.SkipWithError(("missing data: " + d.error).c_str());
    return;
  }
  const int n = static_cast<int>(state.range(0)), beams = static_cast<int>(state.range(1));
  const ScanSeq& seq = beams > 180 ? d.s360 : d.s180;
  sextant::localizer_bench::ReferenceMcl ref;
  {
    pf::MeasurementModel m({}, view(d));  // the same EDT for the distance table
    ref.width = m.width();
    ref.height = m.height();
    ref.resolution = m.resolution();
    ref.origin_x = m.origin_x();
    ref.origin_y = m.origin_y();
    ref.distance.resize(static_cast<std::size_t>(ref.width) * ref.height);
    for (int r = 0; r < ref.height; ++r) {
      for (int col = 0; col < ref.width; ++col)
        ref.distance[static_cast<std::size_t>(r) * ref.width + col] = m.distance_at(col, r);
    }
  }
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    ref.particles.push_back(
        {d.start.x + 0.1 * g(rng), d.start.y + 0.1 * g(rng), d.start.theta + 0.03 * g(rng), 1.0});
  }
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t prev = k;
    k = (k + 1) % seq.ranges.size();
    const pf::OdometryDelta delta = pf::decompose_odometry(seq.odom[prev], seq.odom[k]);
    ref.update(delta.rot1, delta.trans, delta.rot2, seq.ranges[k], seq.angle_min, seq.angle_inc,
               beams);
    benchmark::DoNotOptimize(ref.particles.data());
  }
}

#ifdef SEXTANT_WITH_MRPT
// The same loop as BM_ReferenceMclUpdate (one odometry increment and one scan per iteration, no
// update rule), through MRPT, after one untimed pass over the 400 scans: MRPT fills its per-cell
// likelihood cache on first use, each new cell by a search of the window of LF_maxCorrsDistance
// (2 m = 81 x 81 cells), so this is the steady state; the eval tool's per-update CPU includes the
// fills. counters: the points MRPT scored in the last update (= beams), and the set's spread.
void mrpt_update(benchmark::State& state, sextant::trajectory_eval::MrptMotionModel model) {
  const Data& d = data();
  if (!d.ok) {
    state.SkipWithError(("missing data: " + d.error).c_str());
    return;
  }
  const int n = static_cast<int>(state.range(0)), beams = static_cast<int>(state.range(1));
  const ScanSeq& seq = beams > 180 ? d.s360 : d.s180;
  pf::ParticleFilterConfig c;
  c.max_particles = n;
  c.max_beams = beams;
  sextant::trajectory_eval::MrptLocalizer f(sextant::trajectory_eval::mrpt_config_from(c, model),
                                            view(d));
  f.init_gaussian(d.start, Eigen::Vector3d(0.01, 0.01, 0.001).asDiagonal());
  // As for our filter, the cycle restarts without motion (the wrap-around jump would be a motion
  // of metres, whose Thrun-model covariance MRPT's getBestMovementEstimation() rejects).
  auto increment = [&](std::size_t prev, std::size_t k) {
    return k == 0 ? pf::Pose2{} : pf::between(seq.odom[prev], seq.odom[k]);
  };
  std::size_t k = 0;
  for (std::size_t w = 0; w < seq.ranges.size(); ++w) {
    const std::size_t prev = k;
    k = (k + 1) % seq.ranges.size();
    f.update(increment(prev, k), seq.ranges[k], seq.angle_min, seq.angle_inc, 0.0, 81.8);
  }
  for (auto _ : state) {
    const std::size_t prev = k;
    k = (k + 1) % seq.ranges.size();
    f.update(increment(prev, k), seq.ranges[k], seq.angle_min, seq.angle_inc, 0.0, 81.8);
    benchmark::DoNotOptimize(f.mean());
  }
  state.counters["scored_points"] = f.last_scored_points();
  // The set's position spread at the end [m]: a tracking set is centimetres wide.
  const std::vector<pf::Pose2> ps = f.particles();
  double mx = 0.0, my = 0.0, v = 0.0;
  for (const auto& p : ps) mx += p.x, my += p.y;
  mx /= static_cast<double>(ps.size());
  my /= static_cast<double>(ps.size());
  for (const auto& p : ps) v += (p.x - mx) * (p.x - mx) + (p.y - my) * (p.y - my);
  state.counters["spread_m"] = std::sqrt(v / static_cast<double>(ps.size()));
}
// Thrun's model draws each particle's increment from the action's 300 samples by a linear scan
// (CPosePDFParticles::drawSingleSample); the Gaussian model samples directly.
void BM_MrptUpdate(benchmark::State& state) {
  mrpt_update(state, sextant::trajectory_eval::MrptMotionModel::kThrun);
}
void BM_MrptGaussianUpdate(benchmark::State& state) {
  mrpt_update(state, sextant::trajectory_eval::MrptMotionModel::kGaussian);
}
#endif

void args(benchmark::internal::Benchmark* b) {
  for (int n : {1000, 5000, 20000, 50000}) {
    for (int beams : {60, 180, 360}) b->Args({n, beams});
  }
  b->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
}

BENCHMARK(BM_ParticleFilterUpdate)->Apply(args);
BENCHMARK(BM_ReferenceMclUpdate)->Apply(args);
#ifdef SEXTANT_WITH_MRPT
// MRPT: a subset (the warm-up pass costs 400 updates per configuration).
void mrpt_args(benchmark::internal::Benchmark* b) {
  b->Args({1000, 180})->Args({5000, 60})->Args({5000, 180})->Args({20000, 60})->Args({20000, 180});
  b->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
}
BENCHMARK(BM_MrptUpdate)->Apply(mrpt_args);
BENCHMARK(BM_MrptGaussianUpdate)->Apply(mrpt_args);
#endif
BENCHMARK(BM_RefinedUpdate)
    ->Args({5000, 30})
    ->Args({5000, 360})
    ->Args({20000, 180})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Collects CPU time per iteration by configuration and prints the comparison at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      const std::string name = r.benchmark_name();
      const auto slash = name.find('/');
      std::pair<int, int> args{0, 0};
      if (slash == std::string::npos ||
          std::sscanf(name.c_str() + slash + 1, "%d/%d", &args.first, &args.second) != 2)
        continue;
      const double ms = r.GetAdjustedCPUTime();  // in the benchmark's unit (ms)
      if (name.rfind("BM_ParticleFilterUpdate", 0) == 0) ours_[args] = ms;
      if (name.rfind("BM_ReferenceMclUpdate", 0) == 0) ref_[args] = ms;
      if (name.rfind("BM_RefinedUpdate", 0) == 0) refined_[args] = ms;
      if (name.rfind("BM_MrptUpdate", 0) == 0) mrpt_[args] = ms;
      if (name.rfind("BM_MrptGaussianUpdate", 0) == 0) mrpt_gauss_[args] = ms;
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const double period_ms = data().scan_period * 1e3;
    std::printf(
        "\nIntel scan period (mean FLASER ipc interval): %.1f ms; target: 20000 particles x 180 "
        "beams < %.1f ms\n",
        period_ms, 0.1 * period_ms);
    // MRPT columns: Thrun's motion model, then the Gaussian one; the ratio is the faster of the
    // two.
    std::printf("%-22s %12s %10s %12s %12s %10s %14s %10s\n", "particles/beams", "ours [ms]",
                "of period", "MRPT Th [ms]", "MRPT G [ms]", "mrpt/ours", "reference [ms]",
                "ref/ours");
    auto get = [](const std::map<std::pair<int, int>, double>& m, std::pair<int, int> k) {
      const auto it = m.find(k);
      return it == m.end() ? 0.0 : it->second;
    };
    for (const auto& [args, ms] : ours_) {
      const double th = get(mrpt_, args), g = get(mrpt_gauss_, args), ref = get(ref_, args);
      const double fastest = th > 0.0 && g > 0.0 ? std::min(th, g) : std::max(th, g);
      std::printf("%10d x %-9d %12.3f %9.2f%% %12.3f %12.3f %10.1f %14.3f %10.1f\n", args.first,
                  args.second, ms, 100.0 * ms / period_ms, th, g, fastest / ms, ref, ref / ms);
    }
    std::printf(
        "(MRPT 0: not run for that configuration, or built without -DSEXTANT_WITH_MRPT=ON)\n");
    // The core's defaults publish a refined pose (BM_RefinedUpdate): the cost a user pays.
    if (!refined_.empty()) std::printf("with the default refined pose:\n");
    for (const auto& [args, ms] : refined_)
      std::printf("%10d x %-9d %12.3f %9.2f%%\n", args.first, args.second, ms,
                  100.0 * ms / period_ms);
  }

 private:
  std::map<std::pair<int, int>, double> ours_, ref_, refined_, mrpt_, mrpt_gauss_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
