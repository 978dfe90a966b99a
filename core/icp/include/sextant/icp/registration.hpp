#pragma once
// Rigid registration of a source cloud onto a target cloud by ICP, in 2D or 3D.
//
//   Registration<3> reg(config);            // sizes every buffer from config.max_points
//   reg.set_target(target_points);          // crop, voxelise, kd-tree, normals (once per cloud)
//   auto r = reg.align(source_points, guess);  // r.transform = target_T_source
//
// Per iteration: each preprocessed source point, moved by the current estimate, takes its
// nearest target point within max_correspondence_distance (kd-tree; exact, but skipped when the
// point has moved too little since its last search to change the answer); pairs are weighted by the
// robust kernel; the increment is the closed-form SVD solution (point-to-point) or one
// Gauss-Newton step on the point-to-plane / point-to-line residual with the target normals.
// Stops when an increment is below translation_epsilon and rotation_epsilon, or after
// max_iterations. With config.coarse_stride > 1 the first iterations use every
// coarse_stride-th source point only (coarse-to-fine, icp_config.hpp).
//
// Memory: allocated in the constructor only; set_target() and align() never allocate and never
// throw. Bad data gives a RegistrationStatus. Not thread-safe: one instance per thread. The
// target span is copied (after preprocessing): callers may reuse their buffers.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "sextant/icp/icp_config.hpp"
#include "sextant/icp/kd_tree.hpp"
#include "sextant/icp/registration_result.hpp"
#include "sextant/icp/rigid_types.hpp"
#include "sextant/icp/voxel_filter.hpp"

namespace sextant::icp {

template <int D>
class Registration {
  static_assert(D == 2 || D == 3, "Registration supports 2D and 3D");

 public:
  // Throws std::invalid_argument naming the field when config.validate() fails (misuse).
  explicit Registration(const IcpConfig& config);

  // Preprocesses and indexes the target. Returns kOk, kEmptyTarget or kTooFewTargetPoints
  // (then align() answers that status until a later set_target() succeeds).
  [[nodiscard]] RegistrationStatus set_target(std::span<const Vec<D>> target);

  // Estimates target_T_source starting from initial_guess (e.g. wheel odometry or a
  // constant-velocity prediction).
  [[nodiscard]] RegistrationResult<D> align(std::span<const Vec<D>> source,
                                            const Isometry<D>& initial_guess);

  // Changes the correspondence gate for later align() calls (adaptive thresholds); values
  // that are not finite and positive are ignored.
  void set_max_correspondence_distance(double distance);
  // Changes the robust kernel scale [m] for later align() calls; same rule.
  void set_kernel_scale(double scale);

  [[nodiscard]] const IcpConfig& config() const noexcept { return config_; }
  // Preprocessed target.
  [[nodiscard]] std::span<const Vec<D>> target_points() const noexcept {
    return {target_.data(), n_target_};
  }
  // Unit normal of target point i (PCA of its normal_neighbors nearest target points), or
  // false when the neighbourhood is degenerate (all points equal, or collinear in 3D).
  // Fitted at most once per point and target, on first use: a map-sized target only pays
  // for the points that are actually matched.
  [[nodiscard]] bool target_normal(std::size_t i, Vec<D>& normal);
  [[nodiscard]] const CloudStats& target_stats() const noexcept { return target_stats_; }

 private:
  // Drops invalid and cropped points, decimates over max_points, voxelises into out.
  CloudStats preprocess(std::span<const Vec<D>> in, std::vector<Vec<D>>& out, std::size_t& n_out);
  void fit_normal(std::size_t i);
  void evaluate(const Isometry<D>& t, RegistrationResult<D>& result);
  // Nearest target point of source point i, now at p (current estimate), within the gate:
  // the exact answer, from the cache when the triangle inequality proves it unchanged.
  [[nodiscard]] Neighbor correspondence(std::size_t i, const Vec<D>& p);

  // What the last exact search around source point i established (reset by every align()):
  // its cached_candidates nearest target points (indices in candidates_), and a bound such
  // that every other target point was at least that far from where the point was.
  struct MatchCache {
    Vec<D> at = Vec<D>::Zero();  // where the point was when searched [m]
    double bound = -1.0;         // [m]; < 0 = never searched
    std::uint32_t count = 0;     // candidates stored
  };

  IcpConfig config_;
  VoxelFilter<D> voxel_;
  KdTree<D> tree_;
  std::vector<Vec<D>> raw_;                 // scratch: valid points before voxelisation
  std::vector<Vec<D>> target_;              // preprocessed target (first n_target_)
  std::vector<Vec<D>> normals_;             // unit normals of target_
  std::vector<std::uint8_t> normal_state_;  // 0 not fitted yet, 1 valid, 2 degenerate
  std::vector<Vec<D>> source_;              // preprocessed source of the current align()
  std::vector<MatchCache> cache_;           // per source point, see correspondence()
  std::vector<std::int32_t> candidates_;    // cached_candidates per source point
  std::size_t n_target_ = 0;
  std::size_t n_source_ = 0;
  bool have_normals_ = false;
  RegistrationStatus target_status_ = RegistrationStatus::kNoTarget;
  CloudStats target_stats_;
};

extern template class Registration<2>;
extern template class Registration<3>;

}  // namespace sextant::icp
