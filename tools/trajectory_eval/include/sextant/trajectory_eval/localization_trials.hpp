#pragma once
// Global-localization and kidnapping trials on a Radish run, and their scores, as
// sextant-localize-eval runs them (core/particle_filter/README.md reports them).
//   global  start at a seeded scan with init_global(), kGlobalTrialUpdates updates;
//   kidnap  start at a seeded scan from its reference pose, track kKidnapTrackUpdates updates,
//           skip kKidnapCutSeconds of the log without odometry across (reset_odometry()), then
//           kKidnapAfterUpdates more updates.
// Judged against RadishRun::dense_reference within kSettledXy / kSettledTheta; with
// checked_reference only at scans where the dense reference is checked
// (RadishRun::dense_reference_checked).
#include <cmath>
#include <cstdint>
#include <vector>

#include "sextant/io/grid_map.hpp"
#include "sextant/trajectory_eval/offline_localization.hpp"
#include "sextant/trajectory_eval/radish_log.hpp"

namespace sextant::trajectory_eval {

inline constexpr double kSettledXy = 0.3;                                       // [m]
inline constexpr double kSettledTheta = 10.0 * 3.14159265358979323846 / 180.0;  // [rad]
inline constexpr std::size_t kGlobalTrialUpdates =
    80;  // 30 to converge (the score's limit), 50 to stay
inline constexpr std::size_t kKidnapTrackUpdates = 20;
inline constexpr double kKidnapCutSeconds = 60.0;
inline constexpr std::size_t kKidnapAfterUpdates = 100;
// A trial is "false localized" when the filter reports `localized` while off by more than the
// bounds for more than this many consecutive updates.
inline constexpr int kFalseLocalizedUpdates = 5;

[[nodiscard]] inline double pos_err(const Pose2& a, const Pose2& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}
[[nodiscard]] inline double ang_err(const Pose2& a, const Pose2& b) {
  return std::abs(particle_filter::wrap_angle(a.theta - b.theta));
}

// Fraction of raw scan i's hits (range < max_range) ending within kSelfFitDistance of an
// occupied cell of `map` when the scan is placed at the reference pose `base` (laser offset
// along x applied): how well the reference pose explains its own scan.
inline constexpr double kSelfFitDistance = 0.1;  // [m]
[[nodiscard]] double reference_self_fit(const RadishRun& run, const map_io::GridMap& map,
                                        std::size_t scan, const Pose2& base);
// Reference poses whose own scan fits the map built from the corrected log with fewer than
// kMinReferenceSelfFit of its hits (MIT CSAIL: the poses in fast turns, 71-85 %, where the
// filter's estimate fits 97-100 %) are not trusted: their scans, and the scans whose dense
// reference comes from them, are unmarked in dense_reference_checked. Returns the poses dropped.
inline constexpr double kMinReferenceSelfFit = 0.9;
std::size_t drop_inconsistent_references(RadishRun& run, const map_io::GridMap& map);

// Start scans: one per equal segment of the log, at a seeded position inside it, leaving room
// for `tail` scans after it.
[[nodiscard]] std::vector<std::size_t> start_scans(std::size_t scans, int trials, std::size_t tail,
                                                   std::uint64_t seed);
[[nodiscard]] std::vector<std::size_t> global_start_scans(const RadishRun& run, int trials,
                                                          std::uint64_t seed);
[[nodiscard]] std::vector<std::size_t> kidnap_start_scans(const RadishRun& run, int trials,
                                                          std::uint64_t seed);

// `base` with the trial's start, initialisation, length and filter seed.
[[nodiscard]] OfflineOptions global_trial(OfflineOptions base, std::size_t start,
                                          std::uint64_t filter_seed);
[[nodiscard]] OfflineOptions kidnap_trial(OfflineOptions base, const RadishRun& run,
                                          std::size_t start, std::uint64_t filter_seed);

// Updates counted from the run's start (after_cut false) or the cut (true) until the estimate is
// within the bounds at every later judged update; -1 if it never settles.
[[nodiscard]] int settled_after(const std::vector<OfflineStep>& steps, const RadishRun& run,
                                bool after_cut, bool checked_reference);

struct FalseLocalized {
  int longest = 0;  // longest run of consecutive updates reported localized while off the bounds
  int updates = 0;  // such updates in all
};
// An update whose reference is not checked continues a run that is under way if it is
// localized (counted as off), and ends it if it is not.
[[nodiscard]] FalseLocalized false_localized(const std::vector<OfflineStep>& steps,
                                             const RadishRun& run, bool after_cut,
                                             bool checked_reference);

}  // namespace sextant::trajectory_eval
