// sextant-localize-eval: runs the particle filter over a Radish raw log against a map built
// from the corrected log and scores it (tracking, global localization, kidnapping).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "sextant/io/params.hpp"
#include "sextant/io/ros_map.hpp"
#include "sextant/trajectory_eval/localization_trials.hpp"
#include "sextant/trajectory_eval/map_from_log.hpp"
#ifdef SEXTANT_WITH_MRPT
#include "sextant/trajectory_eval/mrpt_localization.hpp"
#endif
#include "sextant/trajectory_eval/offline_localization.hpp"
#include "sextant/trajectory_eval/radish_log.hpp"
#include "sextant/trajectory_eval/trajectory.hpp"
#include "sextant/trajectory_eval/trajectory_metrics.hpp"
#include "sextant/trajectory_eval/trajectory_png.hpp"

namespace te = sextant::trajectory_eval;
namespace pf = sextant::particle_filter;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr const char* kProgram = "sextant-localize-eval";
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kIntMax = std::numeric_limits<int>::max();
// --particles 0 and --trials 0 stand for these, per mode.
constexpr int kTrackParticles = 5000;
constexpr int kTrialParticles = 20000;  // global and kidnap
constexpr int kGlobalTrials = 50;
constexpr int kKidnapTrials = 20;

constexpr const char* kAbout =
    "Runs particle-filter localization offline on a Radish raw log (odometry + scans) on a map\n"
    "built from the corrected log (or --map), and reports errors against the reference poses\n"
    "(corrected-log scans matched to raw scans by identical ranges). --raw and --corrected are\n"
    "required. The filter's options default to the core's ParticleFilterConfig. Results go to\n"
    "stdout, progress and per-trial lines to stderr. Exit status: 0 done, 1 an input or output\n"
    "failed, 2 bad command line.";

// Defaults are the core's (ParticleFilterConfig), except the odometry source.
const pf::ParticleFilterConfig kDefaults{};
struct Args {
  std::string raw, corrected, map, save_map, mode = "track", tum, png, odometry = "flaser";
  std::string peer = "ours";
  pf::MeasurementModelKind model = kDefaults.measurement.kind;
  pf::RecoverySignal signal = kDefaults.recovery_signal;
  bool repair = true, stamp_repair = true;
  int particles = 0, min_particles = kDefaults.min_particles, beams = kDefaults.max_beams,
      trials = 0;
  double sigma = kDefaults.measurement.sigma_hit, update_min_d = kDefaults.update_min_d,
         update_min_a = kDefaults.update_min_a;
  double alphas[4] = {kDefaults.motion.alpha1, kDefaults.motion.alpha2, kDefaults.motion.alpha3,
                      kDefaults.motion.alpha4};
  double recovery[3] = {kDefaults.alpha_slow, kDefaults.alpha_fast, kDefaults.recovery_ratio};
  double ess = kDefaults.resample_ess_fraction;
  double beam_skip = kDefaults.beam_skip_distance;
  int refine_beams = kDefaults.refine_beams;
  double refine_shift[2] = {kDefaults.refine_max_shift_xy, kDefaults.refine_max_shift_theta};
  bool refine_prior = kDefaults.refine_prior;
  double refine_prior_std[2] = {kDefaults.refine_prior_min_std_xy,
                                kDefaults.refine_prior_min_std_theta};
  double z_rand = kDefaults.measurement.z_rand, max_distance = kDefaults.measurement.max_distance;
  int candidates = kDefaults.global_candidates_per_particle;
  double temper = kDefaults.unlocalized_likelihood_exponent,
         sensor_reset = kDefaults.sensor_reset_ratio;
  double min_obstacle_distance = kDefaults.uniform_min_obstacle_distance;
  int mode_theta_bins = kDefaults.mode.theta_bins;
  int trace = 0;
  bool checked_reference = true;
  double localized_second = kDefaults.localized_max_second_mode_ratio;
  double localized_inliers = kDefaults.localized_min_inlier_fraction;
  double map_resolution = te::MapBuildOptions{}.resolution;
  double map_no_return = te::MapBuildOptions{}.no_return_free_range;
  double map_prob_miss = te::MapBuildOptions{}.prob_miss;
  double scan_latency = 0.0;  // [s]
  double noise_floor[2] = {kDefaults.motion.min_rotation_std, kDefaults.motion.min_translation_std};
  double update_max_interval = kDefaults.update_max_interval;
  std::int64_t seed = static_cast<std::int64_t>(kDefaults.seed);
};

void add_params(sextant::io::ParamTable& p, Args& a) {
  const std::string particles_zero = "0 = " + std::to_string(kTrackParticles) + " in track, " +
                                     std::to_string(kTrialParticles) + " in global/kidnap";
  const std::string trials_zero = "0 = " + std::to_string(kGlobalTrials) + " in global, " +
                                  std::to_string(kKidnapTrials) + " in kidnap";
  p.add("raw", "Radish raw log, LOG.clf or LOG.clf.bz2 (required)", &a.raw);
  p.add("corrected", "its corrected log, LOG-corrected.log.gz (required)", &a.corrected);
  p.add_choice("mode", "what to evaluate", &a.mode,
               {{"track", "track"}, {"global", "global"}, {"kidnap", "kidnap"}, {"all", "all"}});
  p.add_choice("peer",
               "track: run this filter (ours) or a peer; mrpt* = "
               "mrpt::slam::CMonteCarloLocalization2D with the same map, particles (fixed count), "
               "beams, likelihood field and update rule (mrpt_localization.hpp; needs a build with "
               "-DSEXTANT_WITH_MRPT=ON)",
               &a.peer,
               {{"ours", "ours"},
                {"mrpt", "mrpt"},
                {"mrpt-thrun-as-shipped", "mrpt-thrun-as-shipped"},
                {"mrpt-thrun-mrpt-noise", "mrpt-thrun-mrpt-noise"},
                {"mrpt-gaussian", "mrpt-gaussian"}});
  p.add("map", "use this ROS map (FILE.yaml) instead of building one; \"\" = build", &a.map);
  p.add("save_map", "write the built map (FILE.yaml); \"\" = don't", &a.save_map);
  p.add("map_resolution", "cell size of the built map [m], > 0", &a.map_resolution, 0.0, kInf);
  p.add("map_no_return",
        "built map: no-return readings mark free space up to this [m]; 0 ignores them",
        &a.map_no_return, 0.0, kInf);
  p.add("map_prob_miss", "built map: miss probability of the inverse sensor model, in (0, 0.5)",
        &a.map_prob_miss, 0.0, 0.5);
  p.add("particles", "max particles; " + particles_zero, &a.particles, 0, 10'000'000);
  p.add("min_particles", "KLD lower bound (at most --particles)", &a.min_particles, 1, 10'000'000);
  p.add("beams", "beams per update", &a.beams, 1, kIntMax);
  p.add_choice("model", "likelihood field (lf) or map correlation (mc)", &a.model,
               {{"lf", pf::MeasurementModelKind::kLikelihoodField},
                {"mc", pf::MeasurementModelKind::kMapCorrelation}});
  p.add("sigma", "likelihood-field sigma_hit [m]", &a.sigma, 1e-3, kInf);
  p.add("z_rand", "likelihood-field z_rand (z_hit = 1 - z_rand), in (0, 1)", &a.z_rand, 0.0, 1.0);
  p.add("max_distance", "likelihood-field distance clamp [m], > 0", &a.max_distance, 0.0, kInf);
  p.add("beam_skip", "amcl beam skipping distance [m]; 0 = off", &a.beam_skip, 0.0, kInf);
  p.add("refine_beams", "refine the published estimate with this many beams; 0 = off",
        &a.refine_beams, 0, kIntMax);
  p.add_list("refine_shift", "refinement bound from the cluster mean: XY [m], TH [rad]",
             a.refine_shift, 2, 0.0, kInf);
  p.add("refine_prior",
        "refinement prior: the cluster covariance with the --refine-prior-std floors; "
        "--refine-prior XY,TH also sets the floors and turns it on",
        &a.refine_prior);
  p.add_list("refine_prior_std", "std floors of the refinement prior: XY [m], TH [rad], > 0",
             a.refine_prior_std, 2, 0.0, kInf);
  p.add_list("alphas", "odometry noise a1,a2,a3,a4", a.alphas, 4, 0.0, kInf);
  p.add("update_min_d", "translation between updates [m]", &a.update_min_d, 0.0, kInf);
  p.add("update_min_a", "rotation between updates [rad]", &a.update_min_a, 0.0, kInf);
  p.add("update_max_interval", "update after this long even without motion [s]; 0 = off",
        &a.update_max_interval, 0.0, kInf);
  p.add_list("noise_floor",
             "motion noise floors per update: rotation std [rad], translation std [m]; 0,0 = off",
             a.noise_floor, 2, 0.0, kInf);
  p.add_list("recovery",
             "augmented MCL alpha_slow, alpha_fast, recovery_ratio (alpha_slow 0 = no "
             "random-particle injection)",
             a.recovery, 3, 0.0, 1.0);
  p.add_choice("recovery_signal", "what w_slow/w_fast average", &a.signal,
               {{"inlier", pf::RecoverySignal::kInlierFraction},
                {"likelihood", pf::RecoverySignal::kAverageLikelihood}});
  p.add("ess", "resample when ESS < this * N", &a.ess, 0.0, 1.0);
  p.add_choice("odometry",
               "ODOM records interpolated to scan time (odom), or the FLASER odom_* fields, the "
               "pose the logger stamped (flaser)",
               &a.odometry, {{"odom", "odom"}, {"flaser", "flaser"}});
  p.add("scan_latency",
        "scans were taken this long before their stamps [s]: the filter sees each scan at its "
        "stamp minus this, and the error is taken there",
        &a.scan_latency, -1.0, 1.0);
  p.add("odometry_repair",
        "mirror odometry increments that contradict the logged velocity sign (FR-079 logs "
        "reversing as forward)",
        &a.repair);
  p.add("stamp_repair",
        "restore timestamps whose microseconds lost their leading zeros (intel.clf; detected by "
        "its signature, see stamp_repair.hpp)",
        &a.stamp_repair);
  p.add("candidates", "global init: the best N of this many times N uniform poses (N particles)",
        &a.candidates, 1, 1000);
  p.add("temper", "likelihood exponent while not localized, in (0, 1]", &a.temper, 0.0, 1.0);
  p.add("sensor_reset", "re-run the global search if w_fast < this * w_slow; in [0, 1), 0 = off",
        &a.sensor_reset, 0.0, 1.0);
  p.add("min_obstacle_distance", "uniform poses this far from obstacles [m]",
        &a.min_obstacle_distance, 0.0, kInf);
  p.add("mode_theta_bins", "heading bins of the mode clustering; 1 = x, y only", &a.mode_theta_bins,
        1, 3600);
  p.add("localized_second", "localized only if the second mode's weight <= this * the first's",
        &a.localized_second, 0.0, 1.0);
  p.add("localized_inliers",
        "localized only if at least this fraction of the scan's beams fit the map at the pose; "
        "0 = off",
        &a.localized_inliers, 0.0, 1.0);
  p.add_choice("judge_reference",
               "global/kidnap scores: judge only updates where the dense reference agrees with "
               "the corrected poses either side (checked), or all (dense)",
               &a.checked_reference, {{"checked", true}, {"dense", false}});
  p.add("trace", "global/kidnap: print every update of this trial (1-based) on stderr; 0 = none",
        &a.trace, 0, kIntMax);
  p.add("trials", "global: start times; kidnap: trials; " + trials_zero, &a.trials, 0, kIntMax);
  p.add("seed", "base seed", &a.seed, 0, std::numeric_limits<std::int64_t>::max());
  p.add("tum", "track: write PREFIX-estimate.tum and PREFIX-reference.tum; \"\" = don't", &a.tum);
  p.add("png", "track: map + reference (green) + estimate (red) to this file; \"\" = don't",
        &a.png);
}

[[noreturn]] void command_line_error(const std::string& what) {
  std::fprintf(stderr, "%s: command line: %s\n", kProgram, what.c_str());
  std::exit(2);
}

bool is_bool_word(std::string_view v) {
  for (const char* w : {"true", "false", "1", "0", "yes", "no", "on", "off"})
    if (v == w) return true;
  return false;
}

// --refine-prior takes a bool (on|off) or XY,TH: the prior on, with these std floors. The table
// holds them as refine_prior and refine_prior_std, so "--refine-prior XY,TH" (or "=XY,TH") is
// rewritten in place to "--refine-prior-std=XY,TH --refine-prior=on": a later argument still
// wins, and a config file is still applied first.
std::vector<std::string> expand_refine_prior(int argc, char** argv, sextant::io::ParamTable& p) {
  std::vector<std::string> out(argv, argv + std::min(argc, 1));
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--help" || a == "-h") return {argv, argv + argc};  // --help never fails
  }
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string flag = a, value;
    bool has_value = false;
    if (const auto eq = a.find('='); eq != std::string::npos) {
      flag = a.substr(0, eq);
      value = a.substr(eq + 1);
      has_value = true;
    }
    const bool refine_prior = flag == "--refine-prior" || flag == "--refine_prior";
    if (refine_prior && !has_value && i + 1 < argc &&
        std::string_view(argv[i + 1]).substr(0, 2) != "--" && !is_bool_word(argv[i + 1])) {
      value = argv[++i];
      has_value = true;
    } else if (!refine_prior || !has_value || is_bool_word(value)) {
      out.push_back(a);
      continue;
    }
    if (std::string err = p.set("refine_prior_std", value, "command line", flag); !err.empty()) {
      std::fprintf(stderr, "%s: %s (%s takes on, off or XY,TH)\n", kProgram, err.c_str(),
                   flag.c_str());
      std::exit(2);
    }
    out.push_back("--refine-prior-std=" + value);
    out.push_back("--refine-prior=on");
  }
  return out;
}

void parse_args(int argc, char** argv, Args& a) {
  sextant::io::ParamTable p;
  add_params(p, a);
  const std::vector<std::string> args = expand_refine_prior(argc, argv, p);
  std::vector<const char*> argv2;
  for (const std::string& s : args) argv2.push_back(s.c_str());
  sextant::io::parse_command_line_or_exit(p, static_cast<int>(argv2.size()), argv2.data(), kProgram,
                                          kAbout);
  if (a.raw.empty() || a.corrected.empty())
    command_line_error("--raw and --corrected are required (see --help)");
  // Open bounds the table's inclusive ranges cannot state.
  if (!(a.map_resolution > 0.0))
    command_line_error("--map-resolution = " + p.value_text("map_resolution") + " must be > 0");
  if (!(a.map_prob_miss > 0.0 && a.map_prob_miss < 0.5))
    command_line_error("--map-prob-miss = " + p.value_text("map_prob_miss") +
                       " is outside (0, 0.5)");
  if (!(a.z_rand > 0.0 && a.z_rand < 1.0))
    command_line_error("--z-rand = " + p.value_text("z_rand") + " is outside (0, 1)");
  if (!(a.max_distance > 0.0))
    command_line_error("--max-distance = " + p.value_text("max_distance") + " must be > 0");
  if (a.peer != "ours") {
#ifndef SEXTANT_WITH_MRPT
    command_line_error("--peer " + a.peer +
                       ": this build has no MRPT peer (configure with -DSEXTANT_WITH_MRPT=ON)");
#endif
    if (a.mode != "track") command_line_error("--peer " + a.peer + ": only --mode track");
    if (a.odometry != "flaser" || a.scan_latency != 0.0 ||
        a.model != pf::MeasurementModelKind::kLikelihoodField)
      command_line_error("--peer " + a.peer +
                         ": only --odometry flaser, --scan-latency 0, --model lf");
  }
}

te::OfflineOptions base_options(const Args& a, int default_particles) {
  te::OfflineOptions o;
  pf::ParticleFilterConfig& c = o.filter;
  c.max_particles = a.particles > 0 ? a.particles : default_particles;
  c.min_particles = std::min(a.min_particles, c.max_particles);
  c.max_beams = a.beams;
  c.measurement.kind = a.model;
  c.measurement.sigma_hit = a.sigma;
  c.measurement.z_rand = a.z_rand;
  c.measurement.z_hit = 1.0 - a.z_rand;
  c.measurement.max_distance = a.max_distance;
  c.beam_skip_distance = a.beam_skip;
  c.refine_beams = a.refine_beams;
  c.refine_max_shift_xy = a.refine_shift[0];
  c.refine_max_shift_theta = a.refine_shift[1];
  c.refine_prior = a.refine_prior;
  c.refine_prior_min_std_xy = a.refine_prior_std[0];
  c.refine_prior_min_std_theta = a.refine_prior_std[1];
  c.motion = {a.alphas[0], a.alphas[1], a.alphas[2], a.alphas[3]};
  c.update_min_d = a.update_min_d;
  c.update_min_a = a.update_min_a;
  c.update_max_interval = a.update_max_interval;
  c.motion.min_rotation_std = a.noise_floor[0];
  c.motion.min_translation_std = a.noise_floor[1];
  c.seed = static_cast<std::uint64_t>(a.seed);
  c.alpha_slow = a.recovery[0];
  c.alpha_fast = a.recovery[1];
  c.recovery_ratio = a.recovery[2];
  c.recovery_signal = a.signal;
  c.resample_ess_fraction = a.ess;
  c.global_candidates_per_particle = a.candidates;
  c.unlocalized_likelihood_exponent = a.temper;
  c.sensor_reset_ratio = a.sensor_reset;
  c.uniform_min_obstacle_distance = a.min_obstacle_distance;
  c.mode.theta_bins = a.mode_theta_bins;
  c.localized_max_second_mode_ratio = a.localized_second;
  c.localized_min_inlier_fraction = a.localized_inliers;
  o.flaser_odometry = a.odometry == "flaser";
  o.scan_latency_us = static_cast<std::int64_t>(std::llround(a.scan_latency * 1e6));
  return o;
}

using te::ang_err;
using te::false_localized;
using te::FalseLocalized;
using te::kFalseLocalizedUpdates;
using te::pos_err;
using te::settled_after;
using te::start_scans;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1,
                    static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

te::StampedPose stamped(std::int64_t t, const pf::Pose2& p) { return {t, p.x, p.y, p.theta}; }

void print_false_localized(const std::vector<FalseLocalized>& v) {
  int trials = 0, longest = 0, updates = 0;
  for (const auto& f : v) {
    trials += f.longest > kFalseLocalizedUpdates ? 1 : 0;
    longest = std::max(longest, f.longest);
    updates += f.updates;
  }
  std::printf(
      "  false localized (localized while >= 0.3 m or 10 deg off for > %d updates): %d/%zu trials; "
      "longest %d updates, "
      "%d updates in all\n",
      kFalseLocalizedUpdates, trials, v.size(), longest, updates);
}

// --trace K: one line per filter update of global / kidnap trial K (1-based) on stderr.
void trace_steps(const std::vector<te::OfflineStep>& steps, const te::RadishRun& run) {
  for (const auto& s : steps) {
    if (!s.updated) continue;
    const pf::Pose2& ref = run.dense_reference[s.scan];
    std::fprintf(stderr,
                 "  update %zu%s%s: error %.2f m %.1f deg, localized %d, modes %d (second %.3f), "
                 "inliers %.3f, w_fast/w_slow "
                 "%.3f/%.3f, resets %llu, particles %d\n",
                 s.updates, s.after_cut ? " (after cut)" : "",
                 run.reference[s.scan] ? " [ref]" : "", pos_err(s.pose, ref),
                 ang_err(s.pose, ref) * 180.0 / kPi, static_cast<int>(s.localized), s.modes,
                 s.second_mode_weight, s.inlier_fraction, s.w_fast, s.w_slow,
                 static_cast<unsigned long long>(s.sensor_resets), s.particles);
  }
}

int run_track(const Args& a, const te::RadishRun& run, const sextant::map_io::GridMap& map,
              const pf::GridView& view) {
  te::OfflineOptions o = base_options(a, kTrackParticles);
  std::size_t first = 0;
  while (!run.reference[first]) ++first;
  o.start_scan = first;
  o.init_pose = *run.reference[first];
  pf::Stats stats;
  std::vector<te::OfflineStep> steps;
  if (a.peer == "ours") {
    steps = te::run_offline(run, view, o, &stats);
  } else {
#ifdef SEXTANT_WITH_MRPT
    // Fixed particle count: MRPT's set keeps max_particles (no KLD), so ours is compared at
    // --min-particles = --particles.
    const te::MrptMotionModel model = a.peer == "mrpt-gaussian" ? te::MrptMotionModel::kGaussian
                                      : a.peer == "mrpt"        ? te::MrptMotionModel::kThrun
                                      : a.peer == "mrpt-thrun-mrpt-noise"
                                          ? te::MrptMotionModel::kThrunMrptNoise
                                          : te::MrptMotionModel::kThrunAsShipped;
    steps = te::run_offline_mrpt(run, view, o, model);
    for (const auto& s : steps) stats.updates += s.updated ? 1 : 0;
    std::printf(
        "peer %s: mrpt::slam::CMonteCarloLocalization2D, %d particles; localized, modes, scan "
        "fit and the input counters below are our filter's outputs, not reported by the peer\n",
        a.peer.c_str(), o.filter.max_particles);
#endif
  }
  te::Trajectory est, ref, odo, all_est;
  const auto& s0 = run.raw.front_scans[first].robot_pose;
  const pf::Pose2 odom0{s0.x, s0.y, s0.theta};
  std::vector<double> cpu;
  std::size_t not_localized = 0;
  for (const auto& s : steps) {
    all_est.push_back(stamped(s.utime, s.pose));
    if (s.updated) {
      cpu.push_back(s.cpu_seconds);
      if (!s.localized) ++not_localized;
    }
    if (!run.reference[s.scan]) continue;
    est.push_back(stamped(s.utime, s.pose));
    ref.push_back(stamped(s.utime, *run.reference[s.scan]));
    const auto& rp = run.raw.front_scans[s.scan].robot_pose;
    odo.push_back(
        stamped(s.utime, pf::compose(o.init_pose, pf::between(odom0, {rp.x, rp.y, rp.theta}))));
  }
  const FalseLocalized fl = false_localized(steps, run, false, a.checked_reference);
  std::size_t multi_mode = 0;
  std::vector<double> inliers;
  for (const auto& s : steps) {
    multi_mode += s.updated && s.modes > 1 ? 1 : 0;
    if (s.updated) inliers.push_back(s.inlier_fraction);
  }
  te::Trajectory est_fit, ref_fit;
  for (const auto& s : steps) {
    if (!run.reference[s.scan] || te::reference_self_fit(run, map, s.scan, *run.reference[s.scan]) <
                                      te::kMinReferenceSelfFit) {
      continue;
    }
    est_fit.push_back(stamped(s.utime, s.pose));
    ref_fit.push_back(stamped(s.utime, *run.reference[s.scan]));
  }
  const te::TrajectoryErrors e = te::compare_trajectories(est, ref);
  const te::TrajectoryErrors ef = te::compare_trajectories(est_fit, ref_fit);
  const te::TrajectoryErrors eo = te::compare_trajectories(odo, ref);
  std::printf(
      "track: %zu reference poses, %zu scans, %llu updates, particles max %d, beams %d, model %s\n",
      est.size(), steps.size(), static_cast<unsigned long long>(stats.updates),
      o.filter.max_particles, o.filter.max_beams,
      a.model == pf::MeasurementModelKind::kMapCorrelation ? "mc" : "lf");
  std::printf(
      "  filter   ATE trans RMSE %.4f m  mean %.4f  max %.4f | heading RMSE %.3f deg max %.3f deg "
      "| RPE trans RMSE %.4f m heading %.3f deg\n",
      e.ate_translation.rmse, e.ate_translation.mean, e.ate_translation.max,
      e.ate_heading.rmse * 180 / kPi, e.ate_heading.max * 180 / kPi, e.rpe_translation.rmse,
      e.rpe_heading.rmse * 180 / kPi);
  std::printf(
      "  filter on the %zu reference poses whose own scan fits the map (>= %.0f %% of hits within "
      "%.2f m): ATE "
      "trans RMSE %.4f m max %.4f | heading RMSE %.3f deg max %.3f deg\n",
      est_fit.size(), 100.0 * te::kMinReferenceSelfFit, te::kSelfFitDistance,
      ef.ate_translation.rmse, ef.ate_translation.max, ef.ate_heading.rmse * 180 / kPi,
      ef.ate_heading.max * 180 / kPi);
  std::printf(
      "  odometry ATE trans RMSE %.4f m  mean %.4f  max %.4f | heading RMSE %.3f deg max %.3f deg "
      "| RPE trans RMSE %.4f m heading %.3f deg\n",
      eo.ate_translation.rmse, eo.ate_translation.mean, eo.ate_translation.max,
      eo.ate_heading.rmse * 180 / kPi, eo.ate_heading.max * 180 / kPi, eo.rpe_translation.rmse,
      eo.rpe_heading.rmse * 180 / kPi);
  std::printf(
      "  lost (error > 0.3 m) at %zu of %zu reference poses; updates not 'localized': %zu\n",
      static_cast<std::size_t>(
          std::count_if(est.begin(), est.end(),
                        [&, k = std::size_t{0}](const te::StampedPose& p) mutable {
                          const auto& r = ref[k++];
                          return std::hypot(p.x - r.x, p.y - r.y) >= 0.3;
                        })),
      est.size(), not_localized);
  std::printf(
      "  false localized (localized while >= 0.3 m or 10 deg off): longest %d updates, %d updates "
      "in all; "
      "updates with > 1 mode: %zu\n",
      fl.longest, fl.updates, multi_mode);
  std::printf("  scan fit at the estimate (inlier fraction, updates): p1 %.3f p5 %.3f p50 %.3f\n",
              percentile(inliers, 0.01), percentile(inliers, 0.05), percentile(inliers, 0.5));
  std::printf("  update CPU: mean %.2f ms  p50 %.2f  p99 %.2f  max %.2f ms\n",
              1e3 * (cpu.empty() ? 0.0 : [&] { double s = 0; for (double c : cpu) s += c; return s / cpu.size(); }()),
              1e3 * percentile(cpu, 0.5), 1e3 * percentile(cpu, 0.99), 1e3 * percentile(cpu, 1.0));
  std::printf(
      "  input counters: odometry_time_backwards %llu scans_without_odometry %llu beams_invalid "
      "%llu resamples %llu injected %llu sensor_resets %llu beams_skipped %llu\n",
      static_cast<unsigned long long>(stats.odometry_time_backwards),
      static_cast<unsigned long long>(stats.scans_without_odometry),
      static_cast<unsigned long long>(stats.beams_invalid),
      static_cast<unsigned long long>(stats.resamples),
      static_cast<unsigned long long>(stats.injected_particles),
      static_cast<unsigned long long>(stats.global_candidate_searches),
      static_cast<unsigned long long>(stats.beams_skipped));
  if (!a.tum.empty()) {
    for (const auto& [name, t] :
         {std::pair{"-estimate.tum", &all_est}, std::pair{"-reference.tum", &ref}}) {
      if (std::string err = te::write_tum(a.tum + name, *t); !err.empty()) {
        std::fprintf(stderr, "error: %s\n", err.c_str());
        return 1;
      }
    }
  }
  if (!a.png.empty()) {
    if (std::string err = te::write_trajectory_png(a.png, map, ref, est); !err.empty()) {
      std::fprintf(stderr, "error: %s\n", err.c_str());
      return 1;
    }
  }
  return 0;
}

void print_distribution(const char* what, const std::vector<int>& v, int limit) {
  std::vector<double> ok;
  int failures = 0;
  for (int x : v) {
    if (x >= 0 && x <= limit)
      ok.push_back(x);
    else
      ++failures;
  }
  std::printf(
      "  %s: %zu/%zu within %d updates (%.0f%%); of those p50 %.0f p90 %.0f max %.0f updates; "
      "failures %d\n",
      what, ok.size(), v.size(), limit,
      100.0 * static_cast<double>(ok.size()) / static_cast<double>(v.size()), percentile(ok, 0.5),
      percentile(ok, 0.9), percentile(ok, 1.0), failures);
  std::printf("  per trial:");
  for (int x : v) std::printf(" %d", x);
  std::printf("\n");
}

int run_global(const Args& a, const te::RadishRun& run, const pf::GridView& view) {
  const int trials = a.trials > 0 ? a.trials : kGlobalTrials;
  const auto seed = static_cast<std::uint64_t>(a.seed);
  std::vector<int> settled;
  std::vector<FalseLocalized> wrong;
  const std::size_t horizon = te::kGlobalTrialUpdates;
  for (std::size_t k = 0; const std::size_t start : te::global_start_scans(run, trials, seed)) {
    const te::OfflineOptions o =
        te::global_trial(base_options(a, kTrialParticles), start, seed * 1000 + k++);
    const auto steps = te::run_offline(run, view, o);
    if (a.trace == static_cast<int>(k)) trace_steps(steps, run);
    settled.push_back(settled_after(steps, run, false, a.checked_reference));
    wrong.push_back(false_localized(steps, run, false, a.checked_reference));
    const pf::Pose2 last_ref = steps.empty() ? pf::Pose2{} : run.dense_reference[steps.back().scan];
    const pf::Pose2 last = steps.empty() ? pf::Pose2{} : steps.back().pose;
    std::fprintf(stderr,
                 "global trial %zu/%d: start scan %zu, settled after %d updates, false localized "
                 "%d updates; final "
                 "error %.2f m %.1f deg (estimate %.2f %.2f %.1f deg, reference %.2f %.2f %.1f "
                 "deg; modes %d, localized %d)\n",
                 k, trials, start, settled.back(), wrong.back().longest,
                 steps.empty() ? 0.0 : pos_err(last, last_ref),
                 steps.empty() ? 0.0 : ang_err(last, last_ref) * 180.0 / kPi, last.x, last.y,
                 last.theta * 180.0 / kPi, last_ref.x, last_ref.y, last_ref.theta * 180.0 / kPi,
                 steps.empty() ? 0 : steps.back().modes,
                 steps.empty() ? 0 : static_cast<int>(steps.back().localized));
  }
  std::printf("global: %d seeded start times, particles max %d, beams %d, horizon %zu updates\n",
              trials, a.particles > 0 ? a.particles : kTrialParticles, a.beams, horizon);
  print_distribution("converged (<0.3 m, <10 deg, and stays)", settled, 30);
  print_distribution("converged by the last of the updates", settled, static_cast<int>(horizon));
  print_false_localized(wrong);
  return 0;
}

int run_kidnap(const Args& a, const te::RadishRun& run, const pf::GridView& view) {
  const int trials = a.trials > 0 ? a.trials : kKidnapTrials;
  const auto seed = static_cast<std::uint64_t>(a.seed);
  std::vector<int> settled;
  std::vector<FalseLocalized> wrong;
  for (std::size_t k = 0; const std::size_t start : te::kidnap_start_scans(run, trials, seed)) {
    const te::OfflineOptions o =
        te::kidnap_trial(base_options(a, kTrialParticles), run, start, seed * 2000 + k++);
    const auto steps = te::run_offline(run, view, o);
    if (a.trace == static_cast<int>(k)) trace_steps(steps, run);
    settled.push_back(settled_after(steps, run, true, a.checked_reference));
    wrong.push_back(false_localized(steps, run, true, a.checked_reference));
    const pf::Pose2 last_ref = steps.empty() ? pf::Pose2{} : run.dense_reference[steps.back().scan];
    std::fprintf(stderr,
                 "kidnap trial %zu/%d: start scan %zu, recovered after %d updates, false localized "
                 "%d updates; final "
                 "error %.2f m %.1f deg\n",
                 k, trials, start, settled.back(), wrong.back().longest,
                 steps.empty() ? 0.0 : pos_err(steps.back().pose, last_ref),
                 steps.empty() ? 0.0 : ang_err(steps.back().pose, last_ref) * 180.0 / kPi);
  }
  std::printf(
      "kidnap: %d seeded trials, 20 updates tracking, cut 60 s (no odometry across), 100 updates "
      "after\n",
      trials);
  print_distribution("recovered (<0.3 m, <10 deg, and stays)", settled, 50);
  print_false_localized(wrong);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  parse_args(argc, argv, a);
  // The filter's own checks (ParticleFilterConfig::validate) before the logs are read. Track's
  // options stand for every mode: global and kidnap differ only in the default particle count.
  if (std::string err = base_options(a, kTrackParticles).filter.validate(); !err.empty())
    command_line_error("filter config: " + err);
  std::fprintf(stderr, "loading %s and %s ...\n", a.raw.c_str(), a.corrected.c_str());
  te::RadishRun run;
  if (std::string err = te::load_radish_run(a.raw, a.corrected, run, a.repair, a.stamp_repair);
      !err.empty()) {
    std::fprintf(stderr, "error: %s\n", err.c_str());
    return 1;
  }
  std::fprintf(
      stderr, "%zu raw scans, %zu odometry, %zu matched reference poses, laser offset %.3f m\n",
      run.raw.front_scans.size(), run.raw.odometry.size(), run.matched, run.laser_offset_x);
  std::fprintf(stderr,
               "dense reference checked at %zu of %zu scans (odometry between reference poses "
               "agrees to %.2f m / %.1f deg)\n",
               static_cast<std::size_t>(std::count(run.dense_reference_checked.begin(),
                                                   run.dense_reference_checked.end(), true)),
               run.dense_reference_checked.size(), te::kDenseReferenceAgreementXy,
               te::kDenseReferenceAgreementTheta * 180.0 / kPi);
  std::fprintf(stderr,
               "odometry repair %s: %zu ODOM and %zu FLASER increments mirrored (tv < 0 but moving "
               "forward)\n",
               a.repair ? "on" : "off", run.repair.odom_mirrored, run.repair.scans_mirrored);
  std::fprintf(stderr,
               "stamp repair %s: %zu stamps, %zu below 0.1 s -> %s; %zu repaired; backwards in "
               "file order %zu -> %zu\n",
               a.stamp_repair ? "on" : "off", run.stamps.stamps, run.stamps.below_100ms,
               run.stamps.applied ? "leading zeros were dropped" : "signature absent, unchanged",
               run.stamps.repaired, run.stamps.backwards_before, run.stamps.backwards_after);
  sextant::map_io::GridMap map;
  if (!a.map.empty()) {
    if (std::string err = sextant::map_io::read_ros_map(a.map, map); !err.empty()) {
      std::fprintf(stderr, "error: %s\n", err.c_str());
      return 1;
    }
  } else {
    te::MapBuildOptions mo;
    mo.resolution = a.map_resolution;
    mo.no_return_free_range = a.map_no_return;
    mo.prob_miss = a.map_prob_miss;
    if (std::string err = te::build_map_from_scans(run.corrected.front_scans, mo, map);
        !err.empty()) {
      std::fprintf(stderr, "error: %s: %s\n", a.corrected.c_str(), err.c_str());
      return 1;
    }
    std::fprintf(stderr, "built map %dx%d at %.3f m from %zu corrected scans\n", map.width,
                 map.height, map.resolution, run.corrected.front_scans.size());
    if (!a.save_map.empty()) {
      if (std::string err = sextant::map_io::write_ros_map(a.save_map, map); !err.empty()) {
        std::fprintf(stderr, "error: %s\n", err.c_str());
        return 1;
      }
    }
  }
  {
    std::vector<double> fits;
    for (std::size_t i = 0; i < run.reference.size(); ++i) {
      if (run.reference[i]) fits.push_back(te::reference_self_fit(run, map, i, *run.reference[i]));
    }
    std::fprintf(stderr, "reference poses' own scan fit: min %.3f p1 %.3f p5 %.3f p50 %.3f\n",
                 percentile(fits, 0.0), percentile(fits, 0.01), percentile(fits, 0.05),
                 percentile(fits, 0.5));
  }
  if (a.checked_reference) {
    const std::size_t dropped = te::drop_inconsistent_references(run, map);
    std::fprintf(stderr,
                 "%zu reference poses fit their own scan with < %.0f %% of the hits within %.2f m "
                 "of the map: not judged "
                 "in global/kidnap (dense reference checked at %zu scans)\n",
                 dropped, 100.0 * te::kMinReferenceSelfFit, te::kSelfFitDistance,
                 static_cast<std::size_t>(std::count(run.dense_reference_checked.begin(),
                                                     run.dense_reference_checked.end(), true)));
  }
  const pf::GridView view{map.width,    map.height,   map.resolution,
                          map.origin_x, map.origin_y, map.cells.data()};
  try {
    int rc = 0;
    if (a.mode == "track" || a.mode == "all") rc |= run_track(a, run, map, view);
    if (a.mode == "global" || a.mode == "all") rc |= run_global(a, run, view);
    if (a.mode == "kidnap" || a.mode == "all") rc |= run_kidnap(a, run, view);
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
