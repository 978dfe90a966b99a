// pcl_peer.hpp, with PCL 1.13 (libpcl-dev).
#include "pcl_peer.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include <algorithm>
#include <ctime>

namespace sextant::icp_bench {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

Cloud::Ptr to_pcl(const std::vector<Eigen::Vector3d>& pts) {
  Cloud::Ptr c(new Cloud);
  c->reserve(pts.size());
  for (const auto& p : pts)
    c->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                               static_cast<float>(p.z())));
  return c;
}

// Process CPU time: GICP computes its covariances with OpenMP threads, all of them count.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

template <typename Reg>
PclRun run(Reg& reg, const std::vector<Eigen::Vector3d>& target,
           const std::vector<Eigen::Vector3d>& source, const PclSettings& settings,
           int repetitions) {
  reg.setInputTarget(to_pcl(target));
  reg.setInputSource(to_pcl(source));
  reg.setMaxCorrespondenceDistance(settings.max_correspondence_distance);
  reg.setMaximumIterations(settings.max_iterations);
  if (settings.transformation_epsilon > 0.0)
    reg.setTransformationEpsilon(settings.transformation_epsilon);
  Cloud out;
  std::vector<double> times;
  for (int i = 0; i < std::max(1, repetitions); ++i) {
    const double t0 = cpu_seconds();
    reg.align(out);
    times.push_back(cpu_seconds() - t0);
  }
  std::nth_element(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(times.size() / 2),
                   times.end());
  PclRun r;
  r.seconds = times[times.size() / 2];
  // PCL works in float: re-orthonormalise the rotation before comparing angles (acos of a
  // trace that is off by 1e-7 alone would read as ~0.03 deg).
  const Eigen::Matrix4d m = reg.getFinalTransformation().template cast<double>();
  r.transform = Eigen::Isometry3d::Identity();
  r.transform.linear() =
      Eigen::Quaterniond(Eigen::Matrix3d(m.topLeftCorner<3, 3>())).normalized().toRotationMatrix();
  r.transform.translation() = m.topRightCorner<3, 1>();
  r.converged = reg.hasConverged();
  r.fitness = reg.getFitnessScore(settings.max_correspondence_distance);
  return r;
}

}  // namespace

PclRun run_pcl(PclMethod method, const std::vector<Eigen::Vector3d>& target,
               const std::vector<Eigen::Vector3d>& source, const PclSettings& settings,
               int repetitions) {
  if (method == PclMethod::kIcp) {
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> reg;
    return run(reg, target, source, settings, repetitions);
  }
  pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> reg;
  return run(reg, target, source, settings, repetitions);
}

}  // namespace sextant::icp_bench
