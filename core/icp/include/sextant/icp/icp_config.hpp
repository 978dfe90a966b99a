#pragma once
// Configuration of sextant::icp::Registration<D> (2D and 3D share it).
// Units: metres and radians. ICP makes no random choices: results are a pure function of the
// inputs and this config (no seed needed).
#include <cstddef>
#include <cstdint>
#include <string>

#include "sextant/icp/robust_kernel.hpp"

namespace sextant::icp {

enum class IcpMethod : std::uint8_t {
  kPointToPoint,  // closed-form SVD step per iteration (Arun/Umeyama)
  kPointToPlane,  // Gauss-Newton on n . (R p + t - q) (Chen & Medioni 1992); point-to-line in 2D
};

struct IcpConfig {
  // Buffers hold this many points per cloud; larger clouds are decimated by a uniform stride
  // before voxelisation and counted (sized for a 128k-point Velodyne sweep).
  std::size_t max_points = 131072;
  IcpMethod method = IcpMethod::kPointToPoint;
  // Correspondences farther apart than this are rejected [m] (PCL's default test uses 0.05).
  double max_correspondence_distance = 1.0;
  // Iteration cap (PCL's registration tests use 50).
  int max_iterations = 50;
  // Converged when one iteration moves less than both of these [m], [rad] (PCL's
  // transformation_epsilon 1e-8 is on the squared translation; these are on the norm).
  double translation_epsilon = 1e-6;
  double rotation_epsilon = 1e-6;
  RobustKernel kernel = RobustKernel::kNone;
  double kernel_scale = 0.1;  // [m] robust kernel scale k (robust_kernel.hpp)
  // Preprocessing, applied to target and source alike: points outside [min_range, max_range]
  // from the cloud's own origin are cropped (max_range 0 = no upper crop), then a voxel grid of
  // this edge keeps one centroid per voxel (0 = off). 0.25 m matches the PCL reference figures.
  double min_range = 0.0;
  double max_range = 0.0;
  double voxel_size = 0.0;
  // Points with any |coordinate| above this are treated as invalid (counted) [m]: protects the
  // voxel keys and the normal equations from overflow and lost precision.
  double max_abs_coordinate = 1e6;
  // Neighbours used to fit each target normal (PCL examples use 10-20 in 3D; 5 suffices in 2D).
  int normal_neighbors = 10;
  // Estimate target normals even for point-to-point, to evaluate the degeneracy flag.
  bool detect_degeneracy = true;
  // Degenerate when the weakest translation direction is constrained by less than this fraction
  // of the (weighted) correspondences: lambda_min(sum w n n^T) / sum w (a wall alone gives 0,
  // a box gives 1/3 in 3D and 1/2 in 2D). 0.02 flags corridors and single walls in the tests.
  double degeneracy_threshold = 0.02;
  // Fewer matched pairs than this gives kTooFewCorrespondences (and fewer valid points than
  // this gives kTooFew*Points): 10 over-determines the 6 dof with margin.
  std::size_t min_correspondences = 10;
  // kd-tree leaf size (nanoflann's default is 10).
  std::size_t kd_leaf_size = 10;
  // Each source point keeps the target points found by its last kd-tree search (its k
  // nearest) and reuses them while the triangle inequality proves its nearest neighbour is
  // among them, so later iterations, which move points by millimetres, search rarely; the
  // correspondences stay exact. 2 (the nearest and the second nearest) gave the lowest
  // velodyne_pair align time in bench_icp (2, 3, 4, 6, 8, 12, 16 measured: more candidates cost
  // more per search than they save in searches). Memory: 4 bytes per candidate per max_points.
  std::size_t cached_candidates = 2;

  // Coarse-to-fine: while the estimate is still far off, only every coarse_stride-th source
  // point takes part (1 = off). The first iterations move every point by more than its cached
  // neighbours' margin, so each costs a full kd-tree search per point; on a subsample they find
  // the same basin for a fraction of the searches. Once an iteration moves less than
  // coarse_translation [m] and coarse_rotation [rad], all points take part until convergence,
  // so the answer is that of the full cloud (convergence is only tested on the full cloud).
  // velodyne_pair at 0.25 m voxels (tests/bench/icp): stride 4 halves the align time and
  // lands 0.06 mm / 0.0005 deg from the full-cloud answer.
  std::size_t coarse_stride = 1;
  double coarse_translation = 0.05;
  double coarse_rotation = 0.01;
  // "" when valid, else an error naming the first bad field.
  [[nodiscard]] std::string validate() const;
};

}  // namespace sextant::icp
