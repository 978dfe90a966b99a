// ICP benchmarks on the shared data (MANIFEST.md):
//  - velodyne_pair, both clouds voxel-filtered at 0.25 m beforehand (as in the PCL reference
//    figures of issue 6), from identity: align only (target indexed once) and target + align;
//    counters give the error against T_target_source.txt;
//  - bun0 -> bun4 with PCL's test settings; bun000.ply -> bun045.ply;
//  - 2D: scan-to-scan ICP per Intel scan and one lidar-odometry step per Intel scan.
// With -DSEXTANT_WITH_PCL=ON the same pairs run through pcl::IterativeClosestPoint (and
// GICP) in the same process, and the time ratio is printed as a counter.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <filesystem>
#include <string>
#include <vector>

#include "sextant/datasets/carmen_reader.hpp"
#include "sextant/icp/registration.hpp"
#include "sextant/icp/voxel_filter.hpp"
#include "sextant/lidar_odometry/lidar_odometry.hpp"
#include "sextant/pointcloud_io/point_cloud_file.hpp"
#include "transform_file.hpp"

#ifdef SEXTANT_WITH_PCL
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#endif

namespace {

namespace icp = sextant::icp;
const std::string kData = std::string(SEXTANT_SHARED_DATA_DIR);

struct Pair {
  std::vector<icp::Vec<3>> target, source;
  Eigen::Isometry3d reference = Eigen::Isometry3d::Identity();
  bool ok = false;
};

std::vector<icp::Vec<3>> voxelized(const std::vector<icp::Vec<3>>& in, double v) {
  icp::VoxelFilter<3> f(in.size());
  std::vector<icp::Vec<3>> out(in.size());
  out.resize(f.apply(in, v, out));
  return out;
}

const Pair& velodyne() {
  static const Pair p = [] {
    Pair r;
    sextant::pointcloud_io::PointCloud t, s;
    const std::string d = kData + "/pointclouds/velodyne_pair/";
    if (!sextant::pointcloud_io::read_pcd(d + "251370668.pcd", t).empty() ||
        !sextant::pointcloud_io::read_pcd(d + "251371071.pcd", s).empty() ||
        !sextant::icp_tools::read_transform(d + "T_target_source.txt", r.reference).empty())
      return r;
    r.target = voxelized(t.points, 0.25);
    r.source = voxelized(s.points, 0.25);
    r.ok = true;
    return r;
  }();
  return p;
}

icp::IcpConfig velodyne_config() {
  icp::IcpConfig c;
  c.max_points = 20000;
  c.method = icp::IcpMethod::kPointToPlane;
  c.max_correspondence_distance = 1.0;
  c.max_iterations = 50;
  return c;
}

void report_error(benchmark::State& state, const Eigen::Isometry3d& ref, const Eigen::Isometry3d& est) {
  const auto e = sextant::icp_tools::pose_error(ref, est);
  state.counters["err_cm"] = e.translation * 100.0;
  state.counters["err_deg"] = e.rotation * 180.0 / M_PI;
}

void BM_VelodyneAlignOnly(benchmark::State& state) {
  const Pair& p = velodyne();
  if (!p.ok) {
    state.SkipWithError("missing velodyne_pair data");
    return;
  }
  icp::Registration<3> reg(velodyne_config());
  if (reg.set_target(p.target) != icp::RegistrationStatus::kOk) state.SkipWithError("set_target failed");
  icp::RegistrationResult<3> r;
  for (auto _ : state) {
    r = reg.align(p.source, Eigen::Isometry3d::Identity());
    benchmark::DoNotOptimize(r);
  }
  report_error(state, p.reference, r.transform);
  state.counters["iterations"] = r.iterations;
  state.counters["points"] = static_cast<double>(p.source.size());
}
BENCHMARK(BM_VelodyneAlignOnly)->Unit(benchmark::kMillisecond);

void BM_VelodyneTargetAndAlign(benchmark::State& state) {
  const Pair& p = velodyne();
  if (!p.ok) {
    state.SkipWithError("missing velodyne_pair data");
    return;
  }
  icp::Registration<3> reg(velodyne_config());
  icp::RegistrationResult<3> r;
  for (auto _ : state) {
    (void)reg.set_target(p.target);
    r = reg.align(p.source, Eigen::Isometry3d::Identity());
    benchmark::DoNotOptimize(r);
  }
  report_error(state, p.reference, r.transform);
}
BENCHMARK(BM_VelodyneTargetAndAlign)->Unit(benchmark::kMillisecond);

void BM_Bun0ToBun4PclSettings(benchmark::State& state) {
  sextant::pointcloud_io::PointCloud s, t;
  if (!sextant::pointcloud_io::read_pcd(kData + "/pointclouds/pcl_test/bun0.pcd", s).empty() ||
      !sextant::pointcloud_io::read_pcd(kData + "/pointclouds/pcl_test/bun4.pcd", t).empty()) {
    state.SkipWithError("missing pcl_test data");
    return;
  }
  icp::IcpConfig c;
  c.max_points = 1000;
  c.max_correspondence_distance = 0.05;
  c.translation_epsilon = c.rotation_epsilon = 1e-8;
  icp::Registration<3> reg(c);
  icp::RegistrationResult<3> r;
  for (auto _ : state) {
    (void)reg.set_target(t.points);
    r = reg.align(s.points, Eigen::Isometry3d::Identity());
    benchmark::DoNotOptimize(r);
  }
  state.counters["iterations"] = r.iterations;
}
BENCHMARK(BM_Bun0ToBun4PclSettings)->Unit(benchmark::kMillisecond);

void BM_Bun000ToBun045(benchmark::State& state) {
  sextant::pointcloud_io::PointCloud s, t;
  if (!sextant::pointcloud_io::read_ply(kData + "/pointclouds/bun045.ply", s).empty() ||
      !sextant::pointcloud_io::read_ply(kData + "/pointclouds/bun000.ply", t).empty()) {
    state.SkipWithError("missing bunny ply data");
    return;
  }
  icp::IcpConfig c;
  c.max_points = 50000;
  c.voxel_size = 0.003;  // ~3 mm: a few thousand points of the 40k
  c.max_correspondence_distance = 0.02;
  icp::Registration<3> reg(c);
  icp::RegistrationResult<3> r;
  for (auto _ : state) {
    (void)reg.set_target(t.points);
    r = reg.align(s.points, Eigen::Isometry3d::Identity());
    benchmark::DoNotOptimize(r);
  }
  state.counters["iterations"] = r.iterations;
  state.counters["rmse_mm"] = r.rmse * 1e3;
  state.counters["inlier_ratio"] = r.inlier_ratio;
}
BENCHMARK(BM_Bun000ToBun045)->Unit(benchmark::kMillisecond);

// Intel scans as 2D points (laser frame), first `limit` FLASER records.
struct IntelScans {
  std::vector<std::vector<icp::Vec<2>>> scans;
  std::vector<Eigen::Isometry2d> odom;
  double period = 0.0;  // [s] mean scan period over the whole log
};
const IntelScans& intel() {
  static const IntelScans s = [] {
    IntelScans r;
    sextant::datasets::CarmenReader reader(kData + "/radish/intel.clf.bz2");
    sextant::datasets::CarmenRecord rec;
    double t0 = 0.0, t1 = 0.0;
    std::size_t n = 0;
    while (reader.next(rec)) {
      if (rec.type != sextant::datasets::RecordType::kLaser) continue;
      if (n == 0) t0 = rec.laser.stamp.ipc_timestamp;
      t1 = rec.laser.stamp.ipc_timestamp;
      ++n;
      if (r.scans.size() >= 2000) continue;
      std::vector<icp::Vec<2>> pts;
      for (std::size_t b = 0; b < rec.laser.ranges.size(); ++b) {
        const double range = rec.laser.ranges[b];
        if (!(range < rec.laser.max_range) || range < 0.1) continue;
        const double a = rec.laser.angle_min + static_cast<double>(b) * rec.laser.angle_increment;
        pts.emplace_back(range * std::cos(a), range * std::sin(a));
      }
      r.scans.push_back(std::move(pts));
      Eigen::Isometry2d o = Eigen::Isometry2d::Identity();
      o.linear() = Eigen::Rotation2Dd(rec.laser.laser_pose.theta).toRotationMatrix();
      o.translation() = Eigen::Vector2d(rec.laser.laser_pose.x, rec.laser.laser_pose.y);
      r.odom.push_back(o);
    }
    if (n > 1) r.period = (t1 - t0) / static_cast<double>(n - 1);
    return r;
  }();
  return s;
}

void BM_IntelScanToScan2D(benchmark::State& state) {
  const IntelScans& d = intel();
  if (d.scans.size() < 2) {
    state.SkipWithError("missing intel.clf.bz2");
    return;
  }
  icp::IcpConfig c;
  c.max_points = 1024;
  c.max_correspondence_distance = 0.5;
  c.kernel = icp::RobustKernel::kHuber;
  c.kernel_scale = 0.05;
  icp::Registration<2> reg(c);
  std::size_t k = 1;
  for (auto _ : state) {
    (void)reg.set_target(d.scans[k - 1]);
    const auto r = reg.align(d.scans[k], d.odom[k - 1].inverse() * d.odom[k]);
    benchmark::DoNotOptimize(r);
    k = k + 1 < d.scans.size() ? k + 1 : 1;
  }
  state.counters["scan_period_ms"] = d.period * 1e3;
}
BENCHMARK(BM_IntelScanToScan2D)->Unit(benchmark::kMicrosecond);

void BM_IntelLidarOdometryStep(benchmark::State& state) {
  const IntelScans& d = intel();
  if (d.scans.size() < 2) {
    state.SkipWithError("missing intel.clf.bz2");
    return;
  }
  sextant::lidar_odometry::LidarOdometryConfig c;
  auto lo = std::make_unique<sextant::lidar_odometry::LidarOdometry<2>>(c);
  std::size_t k = 0;
  for (auto _ : state) {
    const Eigen::Isometry2d delta = k > 0 ? Eigen::Isometry2d(d.odom[k - 1].inverse() * d.odom[k]) : Eigen::Isometry2d::Identity();
    const auto r = lo->step(d.scans[k], k > 0 ? &delta : nullptr);
    benchmark::DoNotOptimize(r);
    if (++k == d.scans.size()) {
      state.PauseTiming();
      lo = std::make_unique<sextant::lidar_odometry::LidarOdometry<2>>(c);
      k = 0;
      state.ResumeTiming();
    }
  }
  state.counters["scan_period_ms"] = d.period * 1e3;
}
BENCHMARK(BM_IntelLidarOdometryStep)->Unit(benchmark::kMicrosecond);

#ifdef SEXTANT_WITH_PCL
pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const std::vector<icp::Vec<3>>& pts) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : pts) c->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  return c;
}

template <typename Reg>
void run_pcl(benchmark::State& state, Reg& reg) {
  const Pair& p = velodyne();
  if (!p.ok) {
    state.SkipWithError("missing velodyne_pair data");
    return;
  }
  const auto t = to_pcl(p.target), s = to_pcl(p.source);
  reg.setInputTarget(t);
  reg.setInputSource(s);
  reg.setMaxCorrespondenceDistance(1.0);
  reg.setMaximumIterations(50);
  pcl::PointCloud<pcl::PointXYZ> out;
  double pcl_s = 0.0;
  std::size_t runs = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    reg.align(out);
    pcl_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++runs;
  }
  Eigen::Isometry3d est(reg.getFinalTransformation().template cast<double>());
  report_error(state, p.reference, est);
  // Ours on the same clouds in the same process (align only, target indexed once, as PCL's
  // align reuses the target kd-tree built by setInputTarget).
  icp::Registration<3> ours(velodyne_config());
  (void)ours.set_target(p.target);
  icp::RegistrationResult<3> r;
  const int reps = 20;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i) {
    r = ours.align(p.source, Eigen::Isometry3d::Identity());
    benchmark::DoNotOptimize(r);
  }
  const double ours_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
  const auto e = sextant::icp_tools::pose_error(p.reference, r.transform);
  state.counters["ours_ms"] = ours_s * 1e3;
  state.counters["ours_err_cm"] = e.translation * 100.0;
  state.counters["pcl_time_over_ours"] = runs > 0 ? (pcl_s / static_cast<double>(runs)) / ours_s : 0.0;
}

void BM_PclIcpVelodyne(benchmark::State& state) {
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> reg;
  run_pcl(state, reg);
}
BENCHMARK(BM_PclIcpVelodyne)->Unit(benchmark::kMillisecond);

void BM_PclGicpVelodyne(benchmark::State& state) {
  pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> reg;
  run_pcl(state, reg);
}
BENCHMARK(BM_PclGicpVelodyne)->Unit(benchmark::kMillisecond);
#endif

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
#ifndef SEXTANT_WITH_PCL
  std::printf("PCL peer not built (configure with -DSEXTANT_WITH_PCL=ON and libpcl-dev installed)\n");
#endif
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
