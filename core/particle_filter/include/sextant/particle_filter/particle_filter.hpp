#pragma once
// Monte Carlo localization on a known 2D grid map (Probabilistic Robotics ch. 8):
//   motion      odometry motion model (table 5.6) on the odometry increment between filter
//               updates, odometry interpolated to the scan time;
//   measurement likelihood field (table 6.3) or map correlation (eq. 6.34), beams subsampled;
//   weights     kept in log space, normalised by their maximum;
//   resampling  systematic (table 4.4) when ESS = (sum w)^2 / sum w^2 < resample_ess_fraction * N;
//   recovery    augmented MCL (table 8.3): w_slow/w_fast averages of the per-beam likelihood or
//               of the scan's inlier fraction at the estimate (RecoverySignal),
//               random particles uniform over free cells with probability
//               max(0, 1 - w_fast/(recovery_ratio w_slow));
//   adaptation  KLD-sampling (Fox 2003, eq. 11): N = (k-1)/(2 eps) {1 - 2/(9(k-1)) +
//   sqrt(2/(9(k-1))) z}^3
//               from the k non-empty pose bins, clamped to [min_particles, max_particles];
//   global      uniform over free cells >= uniform_min_obstacle_distance from obstacles; the
//               first update keeps the best N of K*N uniform poses scored against its scan
//               (global_candidates_per_particle), optionally re-run as a sensor reset;
//   estimate    weighted mean of the dominant cluster of connected occupied (x, y, theta) bins
//               (mode_finder.hpp; circular mean for heading) and its weighted covariance; the
//               number of modes and the two heaviest are reported, and `localized` needs one
//               dominant mode whose pose fits the scan (localized_* below).
// Frames: poses are of base_link in the map frame; odometry is base_link in the odom frame.
// Memory: every buffer is sized at construction from the config; update() never allocates,
// never throws, and counts each bad input in Stats. Deterministic for a given config.seed.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "sextant/particle_filter/bin_table.hpp"
#include "sextant/particle_filter/grid_view.hpp"
#include "sextant/particle_filter/measurement_model.hpp"
#include "sextant/particle_filter/mode_finder.hpp"
#include "sextant/particle_filter/motion_model.hpp"
#include "sextant/particle_filter/odometry_buffer.hpp"
#include "sextant/particle_filter/pose2.hpp"
#include "sextant/particle_filter/scan_view.hpp"

namespace sextant::particle_filter {

// What the augmented-MCL averages w_slow / w_fast track.
enum class RecoverySignal {
  kAverageLikelihood,  // table 8.3: the weighted average measurement likelihood (per-beam geometric
                       // mean)
  kInlierFraction,     // fraction of beams ending within inlier_distance of an obstacle at the
                       // estimate
};

struct ParticleFilterConfig {
  std::uint64_t seed = 1;
  int max_particles = 5000;  // capacity; amcl max_particles default
  int min_particles = 3000;  // KLD lower bound (amcl: 100); Intel tracking RMSE 5.6 cm at 1000, 4.7
                             // cm at 3000 (on Intel and FR-079)
  OdometryMotionNoise motion;
  MeasurementModelConfig measurement;
  int max_beams = 30;  // beams used per scan, evenly subsampled (amcl laser_max_beams; 30 beat
                       // 60/120/180 on Intel)
  int max_scan_ranges = 1100;          // largest scan accepted (beam buffers are sized from it)
  Pose2 laser_pose;                    // laser in base_link [m, m, rad]
  double resample_ess_fraction = 0.5;  // resample when ESS < this * N (Doucet's common choice)
  // Augmented MCL (table 8.3), on by default together with the sensor reset below.
  // recovery_ratio 0.01 keeps uniform injection practically off (the sensor reset does the work):
  // with 0.7 injection made the sharp (sigma_hit 0.07) Intel track jump to look-alike places.
  // Kidnap and global figures per log, and which logs chose each value: README "Defaults chosen
  // leave-one-out".
  double alpha_slow =
      0.001;  // long-term rate; PR section 8.3.5 suggests e.g. 0.001 (alpha_slow << alpha_fast)
  // Short-term rate. 0.3 chosen on Intel and FR-079 from {0.1, 0.2, 0.3} by kidnap recoveries
  // within 50 updates (40/40 against 37/40 at 0.1): w_fast falls below sensor_reset_ratio *
  // w_slow 2-3 updates after a kidnap, against 8 at 0.1 (README "Defaults chosen
  // leave-one-out").
  double alpha_fast = 0.3;
  // Injection probability max(0, 1 - w_fast / (recovery_ratio * w_slow)); 1.0 is table 8.3.
  RecoverySignal recovery_signal = RecoverySignal::kInlierFraction;
  double recovery_ratio =
      0.01;  // inject only once the signal falls below 1 % of its long-term level
  double inlier_distance = 0.2;  // [m] ~3 sigma_hit
  bool kld_sampling = true;
  double kld_epsilon = 0.05;  // KLD error bound (Fox 2003 evaluates 0.015..0.3; amcl uses 0.01)
  double kld_z = 2.326;       // upper (1 - delta) standard normal quantile, delta = 0.01 (Fox 2003)
  double kld_bin_xy = 0.5;    // [m] amcl's pf histogram bin
  double kld_bin_theta = 0.17453292519943295;  // [rad] 10 deg, amcl's bin
  ModeFinderConfig mode;  // clusters of the cloud: the estimate is the heaviest one's mean
  // Motion that triggers an update. amcl uses 0.2 m / pi/6; on Intel 0.05 m / 0.05 rad gave a
  // tracking RMSE of 5.9 cm against 8.9 cm (chosen on Intel and FR-079), at ~5x the update rate.
  double update_min_d = 0.05;  // [m]
  double update_min_a = 0.05;  // [rad]
  // [s] update anyway once this long has passed since the last update, even without odometry
  // motion: with the motion noise floors (motion.min_rotation_std / min_translation_std) the set
  // then follows a turn the odometry missed instead of waiting for the next odometry motion.
  // 0 = only after motion, as amcl. 0.5 s with the default floors: see motion_model.hpp (0.25 s:
  // FR-079 heading 1.34 deg but 2 poses > 0.3 m; 1 s with floors 0.01 / 0.005: 1.52 deg).
  double update_max_interval = 0.5;
  std::size_t odometry_buffer = 512;  // odometry entries kept (> 5 s at 100 Hz)
  std::int64_t max_odometry_hold_us =
      500000;  // a scan up to this after the newest odometry uses it
  // "Concentrated" = the dominant cluster holds >= this weight fraction and its std devs are
  // below the bounds; the refinement and beam skipping run only then.
  double localized_min_cluster_weight = 0.6;
  double localized_max_std_xy = 0.5;      // [m]
  double localized_max_std_theta = 0.25;  // [rad]
  // "Localized" (Estimate::localized) = concentrated, and one mode dominates: the second
  // heaviest cluster holds at most this fraction of the dominant one's weight ...
  double localized_max_second_mode_ratio = 0.1;
  // ... and the published pose fits the scan: at least this fraction of the scan's valid beams
  // (up to refine_beams of them, else max_beams) end within inlier_distance of an obstacle
  // (a scan-to-map check before committing; 0 = off).
  // 0.9: the largest of 0.5, 0.6, ..., 0.9 with fewer than 1 % of the tracking updates below it
  // on Intel and FR-079 (1st percentiles 0.950 / 0.947); a kidnapped filter is at 0.16-0.87
  // (README "Defaults chosen leave-one-out").
  double localized_min_inlier_fraction = 0.9;
  // Scan-driven global initialisation (a sensor reset, Lenser & Veloso 2000, in its simplest
  // form): the first update after init_global() draws global_candidates_per_particle * N uniform
  // poses in chunks of N, scores each against that scan and keeps the N best, uniformly weighted
  // (1 = the plain uniform set of the textbook). FR-079, 25 start times: 52 % converged with 25,
  // 64 % with 100 (on Intel and FR-079); the cost is paid once (100
  // likelihood passes over N particles, ~0.1-0.2 s at N = 20,000 x 30 beams), and after a sensor
  // reset.
  int global_candidates_per_particle = 100;
  // Uniform poses (global init, injection, candidates) only in free cells at least this far from
  // an occupied cell: the robot's centre cannot be closer to a wall than its radius. Default:
  // 0.15 m (smaller than the Pioneer/B21 footprints of the Radish logs). 0 = every free cell.
  double uniform_min_obstacle_distance = 0.15;  // [m]
  // Sensor reset for kidnapping: if w_fast < sensor_reset_ratio * w_slow (the augmented-MCL
  // averages, needs alpha_slow > 0) the next update re-runs the scan-driven global
  // initialisation instead of injecting uniform particles. 0 = off. 0.7: see alpha_slow.
  double sensor_reset_ratio = 0.7;
  // Tempered measurement while not concentrated: log w += exponent * log p(z | x) when the last
  // estimate was not `concentrated` (Estimate::concentrated), 1 otherwise. Beams are not
  // independent, so the product of 30 sharp beam likelihoods is overconfident; in global
  // localization that collapses the set on the first look-alike place. FR-079 global starts: 30 of
  // 50 with 0.3 against 26 untempered at 25 candidates per particle, no change at the default 100
  // (FR-079), so 1 = untempered (the textbook) stays the default.
  double unlocalized_likelihood_exponent = 1.0;
  // Beam skipping (ROS amcl's do_beamskip): while localized, a beam whose endpoint lies within
  // beam_skip_distance of an obstacle for fewer than beam_skip_threshold of the particles
  // (judged on beam_skip_samples particles evenly spread over the set) is left out of this
  // update -- it sees something the map does not have (people, moved furniture). If more than
  // beam_skip_error_threshold of the beams would go, all are kept (the set is probably wrong,
  // not the world). 0 = off. amcl defaults: 0.5 m, 0.3, 0.9.
  double beam_skip_distance = 0.0;  // [m]
  double beam_skip_threshold = 0.3;
  double beam_skip_error_threshold = 0.9;
  int beam_skip_samples = 256;
  // Estimate refinement: while localized, the published pose is moved from the dominant
  // cluster's mean to the nearest local maximum of the likelihood field scored with up to
  // refine_beams beams of the scan (pattern search on x, y, theta: 3x3x3 poses per step, steps
  // from refine_step_xy / refine_step_theta halved down to 1/16 of them), at most
  // refine_max_shift_xy / refine_max_shift_theta from the mean. It runs after every measurement
  // update and also on scans that do not update the filter (too little odometry motion), from
  // the mean carried by the odometry: FR-079's reference turns 6-10 deg within one scan while the
  // odometry reads < 2 deg, no update runs for up to update_max_interval, and the carried mean
  // was 5-13 deg off for those scans. The particles are not changed: only estimate().pose and
  // pose_at(); the recovery signal is taken at the unrefined mean. Why the mean needs it beyond
  // the turns: 30 beams (max_beams) pick the right cluster but leave its mean ~1 deg off; the fit
  // with all beams of the scan is closer. Measured (on Intel and FR-079;
  // seeds 1/2/3): with / without: FR-079 heading RMSE 0.98 / 1.46 deg, ATE 5.8 / 6.7 cm; Intel 3.3
  // / 5.0 cm, 0.55 / 0.76 deg; eval update CPU 1.8-2.4 / 1.5 ms. 360 = every beam of the logs'
  // scans (90: FR-079 1.07 deg). 0 = off (the cluster mean).
  int refine_beams = 360;
  double refine_step_xy = 0.02;     // [m] first step (< half a 5 cm cell)
  double refine_step_theta = 0.01;  // [rad] first step (0.57 deg)
  // Bound from the mean (FR-079, 180 beams, seed 1): 0.1 rad held the misses at 5.7 deg
  // (1.02 deg RMSE); 0.2 rad covers the 10 deg ones (1.00 deg); 0.3 m / 0.3 rad: 0.995 deg.
  double refine_max_shift_xy = 0.2;     // [m]
  double refine_max_shift_theta = 0.2;  // [rad]
  // Optional prior for the refinement: score - 0.5 d' C^-1 d with d the offset from the mean and
  // C the cluster covariance plus these floors squared, so directions the scan does not
  // constrain stay at the filter's mean. Off by default: on the logs it was worse (FR-079
  // 1.02 vs 0.98 deg, Intel 3.7 vs 3.3 cm, seed 1; the 360-beam likelihood is far sharper than
  // the prior wherever the scan constrains the pose, and after an unseen turn the cluster
  // covariance is too small); in the drawn world (sigma_hit 0.2) it keeps translation at the
  // mean's (on Intel and FR-079).
  bool refine_prior = false;
  double refine_prior_min_std_xy = 0.01;      // [m]
  double refine_prior_min_std_theta = 0.005;  // [rad]

  [[nodiscard]] std::string validate() const;
};

struct Estimate {
  Pose2 pose;  // weighted mean of the dominant cluster (refined: see refine_beams), map frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of (x [m], y [m], theta [rad])
  double cluster_weight = 0.0;  // fraction of the total weight in the dominant cluster
  int clusters = 0;             // number of clusters found
  int modes = 0;                // clusters holding >= mode.min_weight of the weight
  // The two heaviest clusters, heaviest first (weight 0: no such cluster); poses are the
  // clusters' weighted means (top_modes[0].pose is the unrefined `pose`).
  std::array<Mode, 2> top_modes{};
  bool concentrated =
      false;  // dominant cluster heavy and tight (localized_min_cluster_weight, *_std_*)
  double inlier_fraction =
      0.0;                 // of the scan's beams at `pose` (see localized_min_inlier_fraction)
  bool localized = false;  // concentrated, one dominant mode, and the pose fits the scan
};

enum class UpdateResult {
  kUpdated,     // motion + measurement applied
  kNoMotion,    // moved less than update_min_d/update_min_a since the last update: nothing done
  kMotionOnly,  // motion applied, scan unusable (no valid beams)
  kRejected,    // input counted as bad, filter unchanged
};

struct Stats {
  std::uint64_t odometry_received = 0;
  std::uint64_t odometry_nonfinite = 0;       // NaN/inf pose: dropped
  std::uint64_t odometry_time_backwards = 0;  // utime <= previous: dropped
  std::uint64_t scans_received = 0;
  std::uint64_t scans_time_backwards = 0;    // utime < previous scan: dropped
  std::uint64_t scans_without_odometry = 0;  // no odometry bracketing the scan time: dropped
  std::uint64_t scans_not_initialized = 0;   // before any init_*(): dropped
  std::uint64_t scans_too_large = 0;         // more than max_scan_ranges: dropped
  std::uint64_t scans_no_valid_beams = 0;    // motion only
  std::uint64_t beams_invalid = 0;           // NaN / out-of-range / max-range beams skipped
  std::uint64_t updates = 0;
  std::uint64_t no_motion_skips = 0;
  std::uint64_t resamples = 0;
  std::uint64_t injected_particles = 0;
  std::uint64_t global_candidate_searches = 0;  // scan-driven (re)initialisations run
  std::uint64_t beams_skipped = 0;              // valid beams left out by beam skipping
};

class ParticleFilter {
 public:
  // Copies what it needs from `map`. Throws std::invalid_argument if config.validate() fails,
  // the map is invalid or has no free cell.
  ParticleFilter(const ParticleFilterConfig& config, const GridView& map);

  // Gaussian initialisation around `mean` (covariance of x, y, theta), max_particles particles.
  void init_gaussian(const Pose2& mean, const Eigen::Matrix3d& covariance) noexcept;
  // Uniform over the free cells, uniform heading, max_particles particles.
  void init_global() noexcept;

  // Odometry pose of base_link in the odom frame. Non-finite or non-increasing utime: counted,
  // dropped.
  void add_odometry(std::int64_t utime, const Pose2& odom) noexcept;
  // Filter update with one scan (see UpdateResult). Never throws, never allocates.
  UpdateResult update(const ScanView& scan) noexcept;
  // Forces the next update to run even without motion (e.g. after an initial pose).
  void force_next_update() noexcept { force_update_ = true; }
  // Forgets the odometry reference (e.g. after a log cut): the next scan's odometry becomes the
  // reference with zero increment.
  void reset_odometry() noexcept;
  // After a clock step (the daemon runtime confirmed a time jump): forgets the odometry
  // reference and the scan time base, so the next scan may be older than the last one, and
  // updates on it. The particles and the estimate are kept.
  void reset_time_base() noexcept {
    reset_odometry();
    any_scan_ = false;
    force_update_ = true;
  }

  [[nodiscard]] const Estimate& estimate() const noexcept { return estimate_; }
  // The estimate carried forward to `utime` by the odometry since the last update (what a
  // localizer publishes between updates: map->odom held, odom->base moving). Falls back to the
  // estimate itself when there is no odometry for `utime`.
  [[nodiscard]] Pose2 pose_at(std::int64_t utime) const noexcept;
  [[nodiscard]] const Stats& stats() const noexcept { return stats_; }
  [[nodiscard]] int particle_count() const noexcept { return n_; }
  [[nodiscard]] std::span<const double> x() const noexcept {
    return {x_.data(), static_cast<std::size_t>(n_)};
  }
  [[nodiscard]] std::span<const double> y() const noexcept {
    return {y_.data(), static_cast<std::size_t>(n_)};
  }
  [[nodiscard]] std::span<const double> theta() const noexcept {
    return {theta_.data(), static_cast<std::size_t>(n_)};
  }
  // Normalised weights (sum 1) of the current particles.
  [[nodiscard]] std::span<const double> weights() const noexcept {
    return {w_.data(), static_cast<std::size_t>(n_)};
  }
  [[nodiscard]] double effective_sample_size() const noexcept { return ess_; }
  [[nodiscard]] double w_slow() const noexcept { return w_slow_; }
  [[nodiscard]] double w_fast() const noexcept { return w_fast_; }
  [[nodiscard]] const MeasurementModel& measurement_model() const noexcept { return model_; }
  [[nodiscard]] const ParticleFilterConfig& config() const noexcept { return config_; }

  // The KLD-sampling particle count for k non-empty bins (Fox 2003 eq. 11), clamped.
  [[nodiscard]] int kld_particle_count(std::size_t k) const noexcept;

 private:
  void motion_update(const OdometryDelta& delta) noexcept;
  int prepare_beams(const ScanView& scan) noexcept;
  [[nodiscard]] bool beam_is_valid(const ScanView& scan, float r) const noexcept;
  // Writes an even subsample of at most `take_max` valid beams of `scan` to `out` (base frame);
  // returns the count written, and the scan's valid beams in *valid_beams if given.
  int select_beams(const ScanView& scan, int take_max, BeamEndpoint* out,
                   int* valid_beams = nullptr) const noexcept;
  // See refine_beams: moves estimate_.pose to a local maximum of the likelihood field; does
  // nothing when refinement is off, the filter is not localized or a global search is pending.
  // `rel`: odometry from the last update to the scan (identity at an update).
  void refine_estimate(const ScanView& scan, const Pose2& rel) noexcept;
  // Beam skipping (see beam_skip_distance): compacts beams_[0, nb) in place, returns the count.
  int skip_unexpected_beams(int nb) noexcept;
  void normalise_weights() noexcept;
  void resample() noexcept;
  void compute_estimate() noexcept;
  [[nodiscard]] Pose2 random_free_pose() noexcept;
  void update_recovery_averages(double w_avg) noexcept;
  [[nodiscard]] double inlier_fraction(const Pose2& pose,
                                       std::span<const BeamEndpoint> beams) const noexcept;
  // Sets estimate_.localized from the concentration, the modes and the scan fit at the published
  // pose (`rel`: odometry from the last update to the scan, as in refine_estimate).
  void decide_localized(const ScanView& scan, const Pose2& rel) noexcept;
  // The scan-driven global initialisation (see global_candidates_per_particle): leaves N
  // particles with their log-likelihood for the current beams in log_l_.
  void global_candidate_search(int beams) noexcept;

  ParticleFilterConfig config_;
  MeasurementModel model_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};

  int n_ = 0;
  std::vector<double> x_, y_, theta_, log_w_, w_;  // current particles (capacity)
  std::vector<double> nx_, ny_, ntheta_, log_l_;   // resampling targets, per-update likelihoods
  std::vector<std::size_t> indices_;
  std::vector<std::int32_t> uniform_cells_;    // free cells far enough from obstacles
  std::vector<double> cx_, cy_, ctheta_, cl_;  // candidate chunk (capacity)
  std::vector<double> merge_;                  // 2 * capacity log-likelihoods
  bool pending_global_search_ = false;
  std::vector<BeamEndpoint> beams_;
  std::vector<BeamEndpoint> refine_beams_;     // max_scan_ranges if refine_beams > 0
  std::vector<double> rx_, ry_, rtheta_, rl_;  // the 27 poses of one refinement step
  BinTable bins_;                              // KLD bins
  ModeFinder modes_;
  OdometryBuffer odometry_;
  bool has_reference_odom_ = false;
  Pose2 reference_odom_;
  std::int64_t last_scan_utime_ = 0;
  std::int64_t last_update_utime_ = 0;  // utime of the last scan that ran the motion update
  bool any_scan_ = false;
  bool initialized_ = false;
  bool force_update_ = true;
  double ess_ = 0.0;
  double w_slow_ = 0.0, w_fast_ = 0.0;
  Estimate estimate_;
  Pose2 mean_pose_;  // the dominant cluster's mean at the last update (estimate_.pose unrefined)
  Stats stats_;
};

}  // namespace sextant::particle_filter
