#pragma once
// The MRPT peer of the particle filter, built only with -DSEXTANT_WITH_MRPT=ON (Debian
// libmrpt-slam-dev, MRPT 2.5): mrpt::slam::CMonteCarloLocalization2D on an
// mrpt::maps::COccupancyGridMap2D holding the same grid, stepped by mrpt::bayes::CParticleFilter
// (pfStandardProposal, fixed sample size, systematic resampling when ESS < ess_fraction), with
// MRPT's likelihood field (lmLikelihoodField_Thrun) and an odometry action
// (CActionRobotMovement2D). MRPT's headers stay in mrpt_localization.cpp.
//
// What is matched to our filter (particle_filter.hpp), so that a difference is MRPT's:
// - the beams: our filter's even subsample of the valid beams (ParticleFilter::select_beams);
//   the others are marked invalid in the CObservation2DRangeScan, its points map is built
//   without MRPT's half-cell spacing filter (which also drops each point after an invalid
//   reading, see mrpt_localization.cpp), and LF_decimation is 1;
// - the likelihood per beam: LF_stdHit = sigma_hit, LF_zRandom = z_rand, LF_maxRange = z_range,
//   LF_maxCorrsDistance = max_distance, and LF_zHit = z_hit / (sqrt(2 pi) sigma_hit), because
//   MRPT's Gaussian term exp(-d^2 / 2 sigma^2) is not normalised and ours (table 6.3) is;
//   the obstacles: cells >= measurement.occupied_threshold are occupied (MRPT value 0), the
//   other known cells free (1), unknown 0.5 (MRPT counts a cell as an obstacle below 0.5);
// - the Thrun motion model: MRPT perturbs rot1, trans, rot2 with standard deviations
//   alfa1 |rot| + alfa2 trans and alfa3 trans + alfa4 (|rot1| + |rot2|) (1st-edition form),
//   ours with variances alpha1 rot^2 + alpha2 trans^2 ... (motion_model.hpp); alfa_i =
//   sqrt(alpha_i) gives both the same noise for a pure rotation or a pure translation. The
//   noise floors become additional_std_XY = min_translation_std, additional_std_phi =
//   min_rotation_std (MRPT adds them on x, y and the heading, ours on trans and rot2).
// Not matched, being MRPT's design: the estimate is the weighted mean of the whole set (ours:
// the heaviest cluster's mean, refined unless refine_beams = 0), no augmented MCL or sensor
// reset, and MRPT's per-cell likelihood cache filled on first use by a window search of
// LF_maxCorrsDistance (ours: an exact distance transform at construction).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "sextant/particle_filter/grid_view.hpp"
#include "sextant/particle_filter/particle_filter.hpp"
#include "sextant/trajectory_eval/offline_localization.hpp"
#include "sextant/trajectory_eval/radish_log.hpp"

namespace sextant::trajectory_eval {

enum class MrptMotionModel {
  // mmThrun, with the weights of the action's sample set normalised before the filter step.
  // MRPT 2.5.8 (and its master as read) leaves them at log_w = 0, and
  // CPosePDFParticles::drawSingleSample then returns the first sample to every particle: the
  // whole set moves by one common noisy increment (kThrunAsShipped).
  kThrun,
  kThrunAsShipped,  // mmThrun exactly as computeFromOdometry() returns it
  // kThrun with MRPT's own TOptions_ThrunModel noise (alfa1..4 0.05, 4 deg/m, 0.01, 0.0057 m/rad;
  // additional std 1 mm, 0.05 deg) instead of ours.
  kThrunMrptNoise,
  // mmGaussian (MRPT's default model): a Gaussian on the increment, std growing linearly with
  // its length and turn; a1..a4 from our alphas (mrpt_localization.cpp), our floors as minStd.
  kGaussian,
};

struct MrptLocalizerConfig {
  int particles = 5000;
  int max_beams = 30;
  particle_filter::MeasurementModelConfig measurement;
  particle_filter::OdometryMotionNoise motion;
  MrptMotionModel motion_model = MrptMotionModel::kThrun;
  int thrun_samples = 300;            // TOptions_ThrunModel::nParticlesCount (MRPT's default)
  double ess_fraction = 0.5;          // TParticleFilterOptions::BETA
  particle_filter::Pose2 laser_pose;  // laser in the base frame
  std::uint64_t seed = 1;             // mrpt::random::getRandomGenerator().randomize()
};

// The peer configuration for a ParticleFilterConfig (particles = max_particles).
[[nodiscard]] MrptLocalizerConfig mrpt_config_from(const particle_filter::ParticleFilterConfig& c,
                                                   MrptMotionModel model);

class MrptLocalizer {
 public:
  // Copies the grid into a COccupancyGridMap2D (the map frame is shifted by the grid's origin
  // inside; poses in and out are in our map frame). Throws std::invalid_argument on a bad map
  // or configuration. Seeds MRPT's global random generator.
  MrptLocalizer(const MrptLocalizerConfig& config, const particle_filter::GridView& map);
  ~MrptLocalizer();
  MrptLocalizer(const MrptLocalizer&) = delete;
  MrptLocalizer& operator=(const MrptLocalizer&) = delete;

  void init_gaussian(const particle_filter::Pose2& mean, const Eigen::Matrix3d& covariance);
  // One CParticleFilter::executeOn(): the odometry increment (in the frame of the previous
  // odometry pose) as the action, the scan (our beam selection) as the sensory frame. A scan
  // with no valid beam moves the particles only.
  void update(const particle_filter::Pose2& odometry_increment, std::span<const float> ranges,
              double angle_min, double angle_increment, double range_min, double range_max);
  [[nodiscard]] particle_filter::Pose2 mean() const;  // CPosePDFParticles::getMean
  // Points the last update scored (= the beams selected).
  [[nodiscard]] int last_scored_points() const;
  [[nodiscard]] int particle_count() const;
  [[nodiscard]] std::vector<particle_filter::Pose2> particles() const;  // in our map frame
  // COccupancyGridMap2D::computeObservationLikelihood() of this scan (our beam selection) at
  // `pose` of the robot: the sum of the log-likelihoods of the scored points.
  [[nodiscard]] double log_likelihood(const particle_filter::Pose2& pose,
                                      std::span<const float> ranges, double angle_min,
                                      double angle_increment, double range_min,
                                      double range_max) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// run_offline() with the MRPT peer in place of our filter: the same events, start, initial
// Gaussian, and the same update rule (update_min_d / update_min_a / update_max_interval from
// options.filter); between updates the pose is the last mean carried by the odometry. FLASER
// odometry only (options.flaser_odometry must be true); no cut (kidnap) support. Filled per
// step: scan, utime, pose, updated, particles, updates, cpu_seconds (thread CPU time of the
// MRPT step: action, observation, executeOn, getMean).
[[nodiscard]] std::vector<OfflineStep> run_offline_mrpt(const RadishRun& run,
                                                        const particle_filter::GridView& map,
                                                        const OfflineOptions& options,
                                                        MrptMotionModel model);

}  // namespace sextant::trajectory_eval
