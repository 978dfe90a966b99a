#include "sextant/localizer/localizer_config.hpp"

namespace sextant::localizer {

std::string LocalizerConfig::validate() const {
  // The parameter table refuses other words; callers that fill the struct themselves get here.
  if (init != "pose" && init != "global") return "init: want pose or global, got '" + init + "'";
  if (model != "lf" && model != "mc") return "model: want lf or mc, got '" + model + "'";
  if (odom_in == scan_in) return "scan_in: must differ from odom_in";
  if (pose_out == particles_out) return "particles_out: must differ from pose_out";
  if (init_sigma_xy <= 0.0 || init_sigma_theta <= 0.0)
    return "init_sigma_xy/init_sigma_theta: must be > 0";
  if (map_to_odom_out == pose_out) return "map_to_odom_out: must differ from pose_out";
  if (global_localization_in == initial_pose_in)
    return "global_localization_in: must differ from initial_pose_in";
  if (std::string e = gate.validate(); !e.empty()) return e;
  // The wait ring is reserved at start: bound it so that a valid config cannot exhaust memory.
  constexpr double kMaxWaitBytes = 256.0 * 1024 * 1024;
  if (scan_wait_for_odometry &&
      4.0 * scan_wait_max_scans * static_cast<double>(filter.max_scan_ranges) > kMaxWaitBytes)
    return "scan_wait_max_scans: " + std::to_string(scan_wait_max_scans) +
           " scans of max_scan_ranges " + std::to_string(filter.max_scan_ranges) +
           " beams exceed 256 MiB of waiting scans";
  return filter_config().validate();
}

particle_filter::ParticleFilterConfig LocalizerConfig::filter_config() const {
  particle_filter::ParticleFilterConfig f = filter;
  f.seed = static_cast<std::uint64_t>(seed);
  f.measurement.kind = model == "mc" ? particle_filter::MeasurementModelKind::kMapCorrelation
                                     : particle_filter::MeasurementModelKind::kLikelihoodField;
  return f;
}

Eigen::Matrix3d LocalizerConfig::init_covariance() const {
  return Eigen::Vector3d(init_sigma_xy * init_sigma_xy, init_sigma_xy * init_sigma_xy,
                         init_sigma_theta * init_sigma_theta)
      .asDiagonal();
}

void add_localizer_params(io::ParamTable& p, LocalizerConfig& c) {
  particle_filter::ParticleFilterConfig& f = c.filter;
  p.add_channel("odom_in", "odometry (sextant::odometry2d_t, base_link in odom)", &c.odom_in);
  p.add_channel("scan_in", "laser scans (sextant::laser_scan_t)", &c.scan_in);
  p.add_channel("initial_pose_in", "re-initialisation (sextant::pose2d_t in map_frame, with cov)",
                &c.initial_pose_in);
  p.add_channel("map_in", "grid tiles (sextant::occupancy_grid_t) when --map is \"\"", &c.map_in);
  p.add_channel("pose_out", "pose estimate with covariance (sextant::pose2d_t), one per used scan",
                &c.pose_out);
  p.add_channel("particles_out", "subsampled particle set (sextant::particle_set_t)",
                &c.particles_out);
  p.add_channel(
      "map_to_odom_out",
      "map -> odom correction (sextant::pose2d_t: odom_frame in map_frame) with each estimate",
      &c.map_to_odom_out);
  p.add_channel("global_localization_in",
                "any sextant::pose2d_t here re-initialises the filter globally",
                &c.global_localization_in);
  p.add("map_frame", "frame of the published poses and of INITIAL_POSE", &c.map_frame);
  p.add("base_frame", "child_frame of the published poses", &c.base_frame);
  p.add("odom_frame", "child_frame of the map -> odom correction", &c.odom_frame);
  p.add("map", "ROS map_server YAML (PGM/PNG); \"\" = assemble the map from map_in tiles", &c.map);
  p.add("map_max_cells", "largest map accepted [cells]; buffers are sized from it",
        &c.map_max_cells, 1, std::int64_t{1} << 28);
  p.add("map_max_tiles", "largest tile count of a map version", &c.map_max_tiles, 1, 1 << 20);
  p.add_choice("init",
               "start: pose (init_x/y/theta, init_sigma_*) or global (uniform over free cells)",
               &c.init, {{"pose", "pose"}, {"global", "global"}});
  p.add("init_x", "initial pose x [m]", &c.init_x, -1e6, 1e6);
  p.add("init_y", "initial pose y [m]", &c.init_y, -1e6, 1e6);
  p.add("init_theta", "initial heading [rad]", &c.init_theta, -10.0, 10.0);
  p.add("init_sigma_xy", "initial std dev of x and y [m]", &c.init_sigma_xy, 1e-6, 1e3);
  p.add("init_sigma_theta", "initial std dev of heading [rad]", &c.init_sigma_theta, 1e-6, 10.0);
  p.add("start_utime", "skip scans before this utime [us] (0 = none); odometry is still buffered",
        &c.start_utime, 0, INT64_MAX);
  p.add("particles_period", "particle-set publication period [s]", &c.particles_period, 0.01,
        3600.0);
  p.add("particles_max_published", "particles per particle_set_t (subsampled)",
        &c.particles_max_published, 1, 1 << 20);
  p.add("seed", "random seed of the filter", &c.seed, 0, INT64_MAX);
  p.add_choice("model", "measurement model: lf (likelihood field) or mc (map correlation)",
               &c.model, {{"lf", "lf"}, {"mc", "mc"}});
  p.add("max_particles", "particle capacity (KLD upper bound)", &f.max_particles, 1, 1 << 22);
  p.add("min_particles", "KLD lower bound", &f.min_particles, 1, 1 << 22);
  p.add("kld_sampling", "adapt the particle count by KLD-sampling", &f.kld_sampling);
  p.add("kld_epsilon", "KLD error bound", &f.kld_epsilon, 1e-4, 1.0);
  p.add("max_beams", "beams used per scan (evenly subsampled)", &f.max_beams, 1, 1 << 16);
  p.add("max_scan_ranges", "largest scan accepted [beams]; larger ones are dropped",
        &f.max_scan_ranges, 1, 1 << 20);
  p.add("alpha1", "odometry noise: rotation from rotation", &f.motion.alpha1, 0.0, 100.0);
  p.add("alpha2", "odometry noise: rotation from translation", &f.motion.alpha2, 0.0, 100.0);
  p.add("alpha3", "odometry noise: translation from translation", &f.motion.alpha3, 0.0, 100.0);
  p.add("alpha4", "odometry noise: translation from rotation", &f.motion.alpha4, 0.0, 100.0);
  p.add("min_rotation_std", "odometry noise floor per update, rotation [rad]",
        &f.motion.min_rotation_std, 0.0, 10.0);
  p.add("min_translation_std", "odometry noise floor per update, translation [m]",
        &f.motion.min_translation_std, 0.0, 10.0);
  p.add("sigma_hit", "likelihood field std dev [m]", &f.measurement.sigma_hit, 1e-4, 10.0);
  p.add("z_hit", "likelihood field hit weight", &f.measurement.z_hit, 0.0, 1.0);
  p.add("z_rand", "likelihood field random weight", &f.measurement.z_rand, 0.0, 1.0);
  p.add("max_distance", "likelihood field distance clamp [m]", &f.measurement.max_distance, 0.01,
        100.0);
  p.add("beam_skip_distance",
        "skip beams near an obstacle for < beam_skip_threshold of the particles [m]; 0 = off",
        &f.beam_skip_distance, 0.0, 100.0);
  p.add("beam_skip_threshold", "fraction of particles a beam must fit to be used",
        &f.beam_skip_threshold, 0.0, 1.0);
  p.add("update_min_d", "translation that triggers a filter update [m]", &f.update_min_d, 0.0,
        100.0);
  p.add("update_min_a", "rotation that triggers a filter update [rad]", &f.update_min_a, 0.0, 10.0);
  p.add("update_max_interval",
        "update after this long even without motion [s]; 0 = only after motion",
        &f.update_max_interval, 0.0, 3600.0);
  p.add("refine_beams",
        "beams for the published pose's refinement (likelihood-field fit around the mean); 0 = off",
        &f.refine_beams, 0, 1 << 16);
  p.add("refine_max_shift_xy", "refinement: largest move from the cluster mean [m]",
        &f.refine_max_shift_xy, 0.0, 10.0);
  p.add("refine_max_shift_theta", "refinement: largest turn from the cluster mean [rad]",
        &f.refine_max_shift_theta, 0.0, 3.2);
  p.add("resample_ess_fraction", "resample when ESS < this * N", &f.resample_ess_fraction, 0.0,
        1.0);
  p.add("alpha_slow", "augmented MCL long-term rate; 0 = no random-particle injection",
        &f.alpha_slow, 0.0, 1.0);
  p.add("alpha_fast", "augmented MCL short-term rate", &f.alpha_fast, 0.0, 1.0);
  p.add("recovery_ratio", "inject when w_fast < ratio * w_slow", &f.recovery_ratio, 0.0, 10.0);
  p.add("sensor_reset_ratio",
        "re-run the global search when w_fast < ratio * w_slow (needs alpha_slow > 0); 0 = off",
        &f.sensor_reset_ratio, 0.0, 0.999);
  p.add("mode_theta_bins", "heading bins of the mode clustering over 2 pi; 1 = position only",
        &f.mode.theta_bins, 1, 3600);
  p.add("mode_min_weight", "a cluster with at least this weight fraction counts as a mode",
        &f.mode.min_weight, 0.0, 1.0);
  p.add("localized_max_second_mode_ratio",
        "localized only if the second mode's weight <= this * the first's",
        &f.localized_max_second_mode_ratio, 0.0, 1.0);
  p.add("localized_min_inlier_fraction",
        "localized only if this fraction of the scan's beams end within inlier_distance of an "
        "obstacle; 0 = off",
        &f.localized_min_inlier_fraction, 0.0, 1.0);
  p.add("laser_x", "laser position in base_link, forward [m]", &f.laser_pose.x, -100.0, 100.0);
  p.add("laser_y", "laser position in base_link, left [m]", &f.laser_pose.y, -100.0, 100.0);
  p.add("laser_yaw", "laser yaw in base_link [rad]", &f.laser_pose.theta, -10.0, 10.0);
  OdometryGateConfig& g = c.gate;
  p.add("gate_enabled",
        "drop odometry samples beyond the limits below (counted as odometry_implausible)",
        &g.enabled);
  p.add("gate_max_speed", "odometry plausibility: largest speed [m/s]", &g.max_speed, 1e-3, 1e3);
  p.add("gate_max_accel", "odometry plausibility: largest acceleration [m/s^2]", &g.max_accel, 1e-3,
        1e4);
  p.add("gate_max_turn_rate", "odometry plausibility: largest turn rate [rad/s]", &g.max_turn_rate,
        1e-3, 1e3);
  p.add("gate_slack_xy", "odometry plausibility: distance allowed on top of the limits [m]",
        &g.slack_xy, 0.0, 100.0);
  p.add("gate_slack_theta", "odometry plausibility: turn allowed on top of the limits [rad]",
        &g.slack_theta, 0.0, 10.0);
  p.add("gate_max_abs_xy", "odometry plausibility: largest |x|, |y| [m]", &g.max_abs_xy, 1.0, 1e12);
  p.add("gate_max_abs_theta", "odometry plausibility: largest |theta| [rad]", &g.max_abs_theta, 1.0,
        1e12);
  p.add("scan_wait_for_odometry",
        "a scan newer than the newest odometry waits for odometry at or after its time (for "
        "ICP_ODOMETRY)",
        &c.scan_wait_for_odometry);
  p.add("scan_wait_max_scans", "scans that may wait for odometry; when full the oldest is used",
        &c.scan_wait_max_scans, 1, 4096);
  p.add("scan_wait_max_s", "a scan waits for odometry at most this long (daemon time) [s]",
        &c.scan_wait_max_s, 0.01, 60.0);
  p.add("max_odometry_hold_us", "a scan up to this after the newest odometry uses it [us]",
        &f.max_odometry_hold_us, 0, 60'000'000);
}

}  // namespace sextant::localizer
