#pragma once
// Error metrics between an estimated and a reference trajectory, given as index-aligned pairs
// (pair k: estimate[k] and reference[k] describe the same instant).
//   ATE: absolute errors e_k = |p_est,k - p_ref,k| and wrap(theta_est,k - theta_ref,k), no
//        alignment (both trajectories are in the map frame).
//   RPE: relative errors over a step of `delta` pairs (Sturm et al., IROS 2012, eq. 1):
//        E_k = (Q_k^-1 Q_{k+delta})^-1 (P_k^-1 P_{k+delta}), translation |E_k.t|, heading
//        E_k.theta.
#include <cstddef>

#include "sextant/trajectory_eval/trajectory.hpp"

namespace sextant::trajectory_eval {

struct ErrorStats {
  std::size_t count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double max = 0.0;
};

struct TrajectoryErrors {
  ErrorStats ate_translation;  // [m]
  ErrorStats ate_heading;      // [rad] of |error|
  ErrorStats rpe_translation;  // [m]
  ErrorStats rpe_heading;      // [rad]
};

// Statistics of non-negative error values (empty input: all zero).
[[nodiscard]] ErrorStats error_stats(std::vector<double> values);

// estimate.size() must equal reference.size(); delta >= 1.
[[nodiscard]] TrajectoryErrors compare_trajectories(const Trajectory& estimate,
                                                    const Trajectory& reference,
                                                    std::size_t delta = 1);

// Pairs each reference pose with the estimate pose nearest in time, within max_dt_us.
// Returns the aligned (estimate, reference) lists.
void associate_by_time(const Trajectory& estimate, const Trajectory& reference,
                       std::int64_t max_dt_us, Trajectory& est_out, Trajectory& ref_out);

}  // namespace sextant::trajectory_eval
