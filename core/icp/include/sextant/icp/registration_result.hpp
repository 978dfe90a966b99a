#pragma once
// Outcome of one Registration<D>::align() call.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "sextant/icp/rigid_types.hpp"

namespace sextant::icp {

enum class RegistrationStatus : std::uint8_t {
  kOk,                     // transform estimated (check degenerate and converged too)
  kNoTarget,               // set_target() never succeeded
  kEmptySource,            // source span empty
  kEmptyTarget,            // target span empty
  kTooFewSourcePoints,     // after dropping invalid (NaN / huge) and cropped points, voxelising
  kTooFewTargetPoints,     //   (duplicates collapse to one point) fewer than min_correspondences
  kTooFewCorrespondences,  // an iteration matched fewer than min_correspondences pairs
  kInvalidInitialGuess,    // non-finite or non-rigid initial guess
  kNumericalFailure,       // the estimate became non-finite (transform reset to the guess)
};

[[nodiscard]] constexpr std::string_view to_string(RegistrationStatus s) {
  switch (s) {
    case RegistrationStatus::kOk:
      return "ok";
    case RegistrationStatus::kNoTarget:
      return "no_target";
    case RegistrationStatus::kEmptySource:
      return "empty_source";
    case RegistrationStatus::kEmptyTarget:
      return "empty_target";
    case RegistrationStatus::kTooFewSourcePoints:
      return "too_few_source_points";
    case RegistrationStatus::kTooFewTargetPoints:
      return "too_few_target_points";
    case RegistrationStatus::kTooFewCorrespondences:
      return "too_few_correspondences";
    case RegistrationStatus::kInvalidInitialGuess:
      return "invalid_initial_guess";
    case RegistrationStatus::kNumericalFailure:
      return "numerical_failure";
  }
  return "unknown";
}

// What preprocessing did to one cloud.
struct CloudStats {
  std::size_t input = 0;       // points given
  std::size_t invalid = 0;     // non-finite or beyond max_abs_coordinate
  std::size_t cropped = 0;     // outside [min_range, max_range]
  std::size_t over_limit = 0;  // dropped by the stride decimation because of max_points
  std::size_t used = 0;        // after voxelisation: what registration works on
};

template <int D>
struct RegistrationResult {
  RegistrationStatus status = RegistrationStatus::kNoTarget;
  // Estimated target_T_source (the initial guess when status != kOk).
  Isometry<D> transform = Isometry<D>::Identity();
  // Covariance of the left increment [translation; rotation] (rigid_types.hpp) at the solution,
  // sigma^2 H^-1 with sigma^2 the residual variance (Censi 2007 neglects the correspondence
  // term; this is the usual Hessian approximation) [m^2, m rad, rad^2].
  DofMat<D> covariance = DofMat<D>::Zero();
  // Information of the left increment, H / sigma^2 with H = sum w J^T J over the final
  // correspondences (the same H and sigma^2 as the covariance, without the eigenvalue floor):
  // rank-deficient along an unobservable direction, e.g. a corridor's axis [1/m^2, 1/(m rad),
  // 1/rad^2]. sigma^2 is floored at (1e-4 m)^2 so that noise-free data stays finite.
  DofMat<D> information = DofMat<D>::Zero();
  // Eigenvalues (ascending) of the Gauss-Newton Hessian H used for the covariance.
  DofVec<D> hessian_eigenvalues = DofVec<D>::Zero();
  // lambda_min(sum w n n^T) / sum w over the final correspondences (1 when not evaluated).
  double translation_constraint = 1.0;
  bool degenerate = false;          // translation_constraint < config.degeneracy_threshold
  bool converged = false;           // stopped on the epsilon test, not the iteration cap
  int iterations = 0;               // ICP iterations run
  std::size_t correspondences = 0;  // final matched pairs
  double inlier_ratio = 0.0;        // correspondences / source points used
  double rmse = 0.0;                // [m] root mean squared distance of the final pairs
  CloudStats source;
  CloudStats target;
};

}  // namespace sextant::icp
