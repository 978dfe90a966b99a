#pragma once
// The PCL peer of bench_icp: pcl::IterativeClosestPoint and pcl::GeneralizedIterativeClosestPoint
// on the same clouds, compiled only with -DSEXTANT_WITH_PCL=ON (its own translation unit, so
// PCL's headers never reach the rest of the benchmark).
#include <Eigen/Geometry>
#include <vector>

namespace sextant::icp_bench {

enum class PclMethod { kIcp, kGicp };

struct PclSettings {
  double max_correspondence_distance = 1.0;  // [m]
  int max_iterations = 50;
  // PCL's transformation_epsilon (on the squared translation of one step, [m^2]); 0 = PCL's
  // default, which in practice runs to max_iterations.
  double transformation_epsilon = 0.0;
};

struct PclRun {
  double seconds = 0.0;  // process CPU time per align() (all threads), median of the repetitions
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();  // target_T_source
  bool converged = false;
  double fitness = 0.0;  // PCL's getFitnessScore(): mean squared distance of the pairs [m^2]
};

// Target indexed once (setInputTarget), then `repetitions` align() calls from identity.
[[nodiscard]] PclRun run_pcl(PclMethod method, const std::vector<Eigen::Vector3d>& target,
                             const std::vector<Eigen::Vector3d>& source,
                             const PclSettings& settings, int repetitions);

}  // namespace sextant::icp_bench
