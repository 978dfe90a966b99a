// ICP benchmarks on the shared data (MANIFEST.md):
//  - velodyne_pair, both clouds voxel-filtered at 0.25 m beforehand (as in the PCL reference
//    figures of tests/bench/icp), from identity: align only (target indexed once) and target +
//    align; counters give the error against T_target_source.txt;
//  - bun0 -> bun4 with PCL's test settings; bun000.ply -> bun045.ply;
//  - 2D: scan-to-scan ICP per Intel scan and one lidar-odometry step per Intel scan.
// With -DSEXTANT_WITH_PCL=ON the same pairs then run through pcl::IterativeClosestPoint and
// GICP (pcl_peer.cpp) in the same process, and a summary prints each method's CPU time, its
// ratio to ours and its error against the pair's reference.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sextant/datasets/carmen_reader.hpp"
#include "sextant/icp/registration.hpp"
#include "sextant/icp/voxel_filter.hpp"
#include "sextant/lidar_odometry/lidar_odometry.hpp"
#include "sextant/pointcloud_io/point_cloud_file.hpp"
#include "transform_file.hpp"

#ifdef SEXTANT_WITH_PCL
#include <algorithm>
#include <ctime>

#include "pcl_peer.hpp"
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
  c.coarse_stride = 4;  // coarse-to-fine (icp_config.hpp); same answer as all points to 0.1 mm
  return c;
}

// PCL's registration test settings: point-to-point, 0.05 gate, 50 iterations, epsilon 1e-8.
icp::IcpConfig bun0_config() {
  icp::IcpConfig c;
  c.max_points = 1000;
  c.max_correspondence_distance = 0.05;
  c.translation_epsilon = c.rotation_epsilon = 1e-8;
  return c;
}

icp::IcpConfig bun045_config() {
  icp::IcpConfig c;
  c.max_points = 50000;
  c.voxel_size = 0.003;  // ~3 mm: a few thousand points of the 40k
  c.max_correspondence_distance = 0.02;
  return c;
}

void report_error(benchmark::State& state, const Eigen::Isometry3d& ref,
                  const Eigen::Isometry3d& est) {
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
  if (reg.set_target(p.target) != icp::RegistrationStatus::kOk)
    state.SkipWithError("set_target failed");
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
  icp::Registration<3> reg(bun0_config());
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
  icp::Registration<3> reg(bun045_config());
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
    const Eigen::Isometry2d delta = k > 0 ? Eigen::Isometry2d(d.odom[k - 1].inverse() * d.odom[k])
                                          : Eigen::Isometry2d::Identity();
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
// Side by side with PCL, same clouds, same process, same settings (voxel size, correspondence
// distance, iteration cap): process CPU time per align() (median of the repetitions, the
// target indexed once for every method) and the error against each pair's reference.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct OursRun {
  double seconds = 0.0;
  icp::RegistrationResult<3> result;
};

OursRun run_ours(const icp::IcpConfig& c, const std::vector<icp::Vec<3>>& target,
                 const std::vector<icp::Vec<3>>& source, int reps) {
  icp::Registration<3> reg(c);
  OursRun out;
  if (reg.set_target(target) != icp::RegistrationStatus::kOk) return out;
  std::vector<double> times;
  for (int i = 0; i < reps; ++i) {
    const double t0 = cpu_seconds();
    out.result = reg.align(source, Eigen::Isometry3d::Identity());
    times.push_back(cpu_seconds() - t0);
  }
  std::nth_element(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(times.size() / 2),
                   times.end());
  out.seconds = times[times.size() / 2];
  return out;
}

// Error of an estimate: against a reference transform (translation [cm], rotation [deg]), or,
// without one, the largest entry difference of the 4x4 matrices against PCL's test expectation.
void print_line(const char* pair, const char* method, double seconds, double ours_seconds,
                const Eigen::Isometry3d& est, const Eigen::Isometry3d* ref, const char* note) {
  std::printf("%-22s %-28s %9.2f ms  x%6.2f of ours", pair, method, seconds * 1e3,
              seconds / ours_seconds);
  if (ref != nullptr) {
    const auto e = sextant::icp_tools::pose_error(*ref, est);
    std::printf("  err %6.2f cm %6.3f deg", e.translation * 100.0, e.rotation * 180.0 / M_PI);
  }
  std::printf("  %s\n", note);
}

void compare_pair(const char* name, const std::vector<icp::Vec<3>>& target,
                  const std::vector<icp::Vec<3>>& source, icp::IcpConfig ours_config,
                  const Eigen::Isometry3d* ref, bool with_gicp, int reps) {
  namespace pb = sextant::icp_bench;
  pb::PclSettings st;
  st.max_correspondence_distance = ours_config.max_correspondence_distance;
  st.max_iterations = ours_config.max_iterations;
  const OursRun ours = run_ours(ours_config, target, source, reps);
  char note[160];
  std::snprintf(note, sizeof note, "iterations %d, %zu/%zu matched, rmse %.4f m",
                ours.result.iterations, ours.result.correspondences, source.size(),
                ours.result.rmse);
  print_line(name,
             ours_config.method == icp::IcpMethod::kPointToPlane ? "ours point-to-plane"
                                                                 : "ours point-to-point",
             ours.seconds, ours.seconds, ours.result.transform, ref, note);
  for (const double eps :
       {0.0, ours_config.translation_epsilon * ours_config.translation_epsilon}) {
    st.transformation_epsilon = eps;
    const pb::PclRun r = pb::run_pcl(pb::PclMethod::kIcp, target, source, st, reps);
    std::snprintf(note, sizeof note, "fitness %.5f m^2", r.fitness);
    print_line(name, eps > 0.0 ? "pcl::ICP (epsilon = ours^2)" : "pcl::ICP (default epsilon)",
               r.seconds, ours.seconds, r.transform, ref, note);
    if (ref == nullptr) {
      const auto d = sextant::icp_tools::pose_error(r.transform, ours.result.transform);
      std::printf("%-22s   ours vs pcl::ICP: %.3f cm %.4f deg apart\n", name, d.translation * 100.0,
                  d.rotation * 180.0 / M_PI);
    }
  }
  if (with_gicp) {
    st.transformation_epsilon = 0.0;
    const pb::PclRun r = pb::run_pcl(pb::PclMethod::kGicp, target, source, st, reps);
    std::snprintf(note, sizeof note, "fitness %.5f m^2", r.fitness);
    print_line(name, "pcl::GICP (default epsilon)", r.seconds, ours.seconds, r.transform, ref,
               note);
  }
}

void compare_with_pcl() {
  std::printf(
      "\n== Side by side with PCL (process CPU time per align, median; ratio = method / ours) "
      "==\n");
  const Pair& v = velodyne();
  if (v.ok) {
    compare_pair("velodyne_pair 0.25m", v.target, v.source, velodyne_config(), &v.reference, true,
                 7);
    icp::IcpConfig c8 = velodyne_config();
    c8.normal_neighbors = 8;
    const OursRun r8 = run_ours(c8, v.target, v.source, 7);
    print_line("velodyne_pair 0.25m", "ours point-to-plane, 8-nn", r8.seconds, r8.seconds,
               r8.result.transform, &v.reference, "normals from 8 instead of 10 neighbours");
    // The PCL figure the speed claim quotes (about 58 ms, 3.3 cm / 0.19 deg) is pcl::ICP at its
    // default iteration cap, 10, with the same 1 m gate: the speed line compares against that run.
    sextant::icp_bench::PclSettings st10;
    st10.max_correspondence_distance = 1.0;
    st10.max_iterations = 10;
    const auto p10 = sextant::icp_bench::run_pcl(sextant::icp_bench::PclMethod::kIcp, v.target,
                                                 v.source, st10, 7);
    print_line("velodyne_pair 0.25m", "pcl::ICP (10 iterations)", p10.seconds, r8.seconds,
               p10.transform, &v.reference, "PCL's default iteration cap; ratio to ours 8-nn");
    const auto e_ours = sextant::icp_tools::pose_error(v.reference, r8.result.transform);
    const auto e_pcl = sextant::icp_tools::pose_error(v.reference, p10.transform);
    std::printf(
        "SPEED LINE velodyne_pair: pcl::ICP 10 it %.2f ms / ours 8-nn %.2f ms = %.1fx; error ours "
        "%.2f cm %.3f deg,"
        " pcl %.2f cm %.3f deg\n",
        p10.seconds * 1e3, r8.seconds * 1e3, p10.seconds / r8.seconds, e_ours.translation * 100.0,
        e_ours.rotation * 180.0 / M_PI, e_pcl.translation * 100.0, e_pcl.rotation * 180.0 / M_PI);
  } else {
    std::printf("velodyne_pair: missing data\n");
  }
  sextant::pointcloud_io::PointCloud s, t;
  if (sextant::pointcloud_io::read_pcd(kData + "/pointclouds/pcl_test/bun0.pcd", s).empty() &&
      sextant::pointcloud_io::read_pcd(kData + "/pointclouds/pcl_test/bun4.pcd", t).empty()) {
    // PCL test/registration/test_registration.cpp, TEST(PCL, IterativeClosestPoint).
    Eigen::Isometry3d ref = Eigen::Isometry3d::Identity();
    Eigen::Matrix3d r;
    r << 0.8806, 0.0365, -0.4724, -0.02354, 0.9992, 0.03326, 0.4732, -0.01817, 0.8808;
    ref.linear() = Eigen::Quaterniond(r).normalized().toRotationMatrix();
    ref.translation() = Eigen::Vector3d(0.03453, -0.001519, 0.04116);
    compare_pair("bun0->bun4 (pcl test)", t.points, s.points, bun0_config(), &ref, true, 15);
  } else {
    std::printf("pcl_test bunnies: missing data\n");
  }
  if (sextant::pointcloud_io::read_ply(kData + "/pointclouds/bun045.ply", s).empty() &&
      sextant::pointcloud_io::read_ply(kData + "/pointclouds/bun000.ply", t).empty()) {
    icp::IcpConfig c = bun045_config();
    const double voxel = c.voxel_size;
    c.voxel_size = 0.0;  // both clouds filtered once here, as for velodyne_pair
    compare_pair("bun045->bun000 3mm", voxelized(t.points, voxel), voxelized(s.points, voxel), c,
                 nullptr, true, 7);
  } else {
    std::printf("bunny ply: missing data\n");
  }
}
#endif

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
#ifndef SEXTANT_WITH_PCL
  std::printf(
      "PCL peer not built (configure with -DSEXTANT_WITH_PCL=ON and libpcl-dev installed)\n");
#endif
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
#ifdef SEXTANT_WITH_PCL
  compare_with_pcl();
#endif
  return 0;
}
