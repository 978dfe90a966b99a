// sextant-localize-eval: runs the particle filter over a Radish raw log against a map built
// from the corrected log and scores it (tracking, global localization, kidnapping).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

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

void usage(FILE* out) {
  std::fprintf(
      out,
      "usage: sextant-localize-eval --raw LOG.clf[.bz2] --corrected LOG-corrected.log.gz "
      "[options]\n"
      "Runs particle-filter localization offline on a Radish raw log (odometry + scans) on a map\n"
      "built from the corrected log (or --map), and reports errors against the reference poses\n"
      "(corrected-log scans matched to raw scans by identical ranges).\n"
      "  --mode track|global|kidnap|all   what to evaluate (default track)\n"
      "  --peer ours|mrpt|mrpt-thrun-as-shipped|mrpt-thrun-mrpt-noise|mrpt-gaussian\n"
      "                                   track: run this filter (default ours); mrpt* =\n"
      "                                   mrpt::slam::CMonteCarloLocalization2D with the same "
      "map,\n"
      "                                   particles (fixed count), beams, likelihood field and\n"
      "                                   update rule (mrpt_localization.hpp; needs a build with\n"
      "                                   -DSEXTANT_WITH_MRPT=ON)\n"
      "  --map FILE.yaml                  use this ROS map instead of building one\n"
      "  --save-map FILE.yaml             write the built map\n"
      "  --map-resolution M               cell size of the built map [m] (default 0.05)\n"
      "  --map-no-return M                built map: no-return readings mark free space up to M "
      "[m],\n"
      "                                   0 ignores them (default: MapBuildOptions')\n"
      "  --map-prob-miss P                built map: miss probability of the inverse sensor "
      "model,\n"
      "                                   in (0, 0.5) (default: MapBuildOptions', 0.46; the "
      "mapper's\n"
      "                                   own default is octomap_server's 0.4)\n"
      "  --particles N                    max particles (default 5000; global/kidnap: 20000 unless "
      "set)\n"
      "  --min-particles N                KLD lower bound (default: the core's, 3000)\n"
      "  --beams N                        beams per update (default: the core's, 30)\n"
      "  --model lf|mc                    likelihood field (default) or map correlation\n"
      "  --sigma S                        likelihood-field sigma_hit [m] (default 0.07)\n"
      "  --z-rand R                       likelihood-field z_rand (z_hit = 1 - R; default: the "
      "core's)\n"
      "  --max-distance M                 likelihood-field distance clamp [m] (default: the "
      "core's)\n"
      "  --beam-skip D                    amcl beam skipping distance [m] (0 = off; default: the "
      "core's)\n"
      "  --refine-beams N                 refine the published estimate with N beams (0 = off; "
      "default: the core's)\n"
      "  --refine-shift XY,TH             refinement bound from the cluster mean [m],[rad] "
      "(default: the core's)\n"
      "  --refine-prior on|off|XY,TH      refinement prior: cluster covariance + these std floors "
      "[m],[rad]\n"
      "                                   (default: the core's)\n"
      "  --alphas a1,a2,a3,a4             odometry noise (default 0.1,0.1,0.1,0.1)\n"
      "  --update-min-d M                 translation between updates [m] (default 0.05)\n"
      "  --update-min-a A                 rotation between updates [rad] (default 0.05)\n"
      "  --update-max-interval S          update after S seconds even without motion (default: the "
      "core's)\n"
      "  --noise-floor R,T                motion noise floors: rotation std [rad], translation std "
      "[m]\n"
      "                                   per update (default: the core's)\n"
      "  --recovery as,af,ratio           augmented-MCL alpha_slow, alpha_fast, recovery_ratio "
      "(default: the\n"
      "                                   core's, 0.001,0.1,0.01; 0,0.1,0.01 = off)\n"
      "  --recovery-signal inlier|likelihood  what w_slow/w_fast average (default inlier)\n"
      "  --ess F                          resample when ESS < F * N (default 0.5)\n"
      "  --odometry odom|flaser           ODOM records interpolated to scan time, or the\n"
      "                                   FLASER odom_* fields (default: the pose the logger "
      "stamped)\n"
      "  --scan-latency S                 scans were taken S seconds before their stamps: the "
      "filter sees\n"
      "                                   stamp - S, the error is taken at that time (default 0)\n"
      "  --odometry-repair on|off         mirror odometry increments that contradict the logged\n"
      "                                   velocity sign (FR-079 logs reversing as forward; default "
      "on)\n"
      "  --stamp-repair on|off            restore timestamps whose microseconds lost their leading "
      "zeros\n"
      "                                   (intel.clf; detected by its signature, see "
      "stamp_repair.hpp; default on)\n"
      "  --candidates K                   global init: best N of K*N uniform poses (default: the "
      "core's)\n"
      "  --temper E                       likelihood exponent while not localized (default: the "
      "core's)\n"
      "  --sensor-reset R                 re-run the global search if w_fast < R w_slow (default: "
      "the core's)\n"
      "  --min-obstacle-distance M        uniform poses this far from obstacles [m] (default: the "
      "core's)\n"
      "  --mode-theta-bins N              heading bins of the mode clustering (1 = x, y only; "
      "default: the core's)\n"
      "  --localized-second R             localized only if the second mode's weight <= R x the "
      "first's\n"
      "                                   (default: the core's)\n"
      "  --localized-inliers F            localized only if >= F of the scan's beams fit the map "
      "at the pose\n"
      "                                   (0 = off; default: the core's)\n"
      "  --judge-reference checked|dense  global/kidnap scores: judge only updates where the dense "
      "reference\n"
      "                                   agrees with the corrected poses either side (default "
      "checked), or all\n"
      "  --trace K                        global/kidnap: print every update of trial K on stderr\n"
      "  --trials N                       global: start times (default 50); kidnap: trials "
      "(default 20)\n"
      "  --seed S                         base seed (default 1)\n"
      "  --tum PREFIX                     track: write PREFIX-estimate.tum and "
      "PREFIX-reference.tum\n"
      "  --png FILE                       track: map + reference (green) + estimate (red)\n"
      "  --help\n");
}

// Defaults are the core's (ParticleFilterConfig), except the odometry source.
const pf::ParticleFilterConfig kDefaults{};
struct Args {
  std::string raw, corrected, map, save_map, mode = "track", tum, png, model = "lf",
                                             odometry = "flaser";
  std::string signal = "inlier", repair = "on", stamp_repair = "on", peer = "ours";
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
  double map_resolution = 0.05;
  double map_no_return = -1.0;  // < 0: MapBuildOptions' default
  double map_prob_miss = te::MapBuildOptions{}.prob_miss;
  double scan_latency = 0.0;  // [s]
  double noise_floor[2] = {kDefaults.motion.min_rotation_std, kDefaults.motion.min_translation_std};
  double update_max_interval = kDefaults.update_max_interval;
  std::uint64_t seed = 1;
};

bool parse_number(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(out);
}

int parse_args(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--help" || k == "-h") {
      usage(stdout);
      std::exit(0);
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "error: %s needs a value (see --help)\n", k.c_str());
      return 2;
    }
    const char* v = argv[++i];
    double d = 0.0;
    auto num = [&](const char* name) {
      if (!parse_number(v, d)) {
        std::fprintf(stderr, "error: %s: '%s' is not a number\n", name, v);
        return false;
      }
      return true;
    };
    if (k == "--raw")
      a.raw = v;
    else if (k == "--corrected")
      a.corrected = v;
    else if (k == "--map")
      a.map = v;
    else if (k == "--save-map")
      a.save_map = v;
    else if (k == "--mode")
      a.mode = v;
    else if (k == "--peer")
      a.peer = v;
    else if (k == "--tum")
      a.tum = v;
    else if (k == "--png")
      a.png = v;
    else if (k == "--model")
      a.model = v;
    else if (k == "--odometry")
      a.odometry = v;
    else if (k == "--recovery-signal")
      a.signal = v;
    else if (k == "--odometry-repair")
      a.repair = v;
    else if (k == "--stamp-repair")
      a.stamp_repair = v;
    else if (k == "--particles") {
      if (!num("--particles") || d < 1) return 2;
      a.particles = static_cast<int>(d);
    } else if (k == "--min-particles") {
      if (!num("--min-particles") || d < 1) return 2;
      a.min_particles = static_cast<int>(d);
    } else if (k == "--beams") {
      if (!num("--beams") || d < 1) return 2;
      a.beams = static_cast<int>(d);
    } else if (k == "--trials") {
      if (!num("--trials") || d < 1) return 2;
      a.trials = static_cast<int>(d);
    } else if (k == "--seed") {
      if (!num("--seed") || d < 0) return 2;
      a.seed = static_cast<std::uint64_t>(d);
    } else if (k == "--sigma") {
      if (!num("--sigma")) return 2;
      a.sigma = d;
    } else if (k == "--update-min-d") {
      if (!num("--update-min-d")) return 2;
      a.update_min_d = d;
    } else if (k == "--update-min-a") {
      if (!num("--update-min-a")) return 2;
      a.update_min_a = d;
    } else if (k == "--noise-floor") {
      if (std::sscanf(v, "%lf,%lf", &a.noise_floor[0], &a.noise_floor[1]) != 2) {
        std::fprintf(stderr, "error: --noise-floor: expected rot_std,trans_std, got '%s'\n", v);
        return 2;
      }
    } else if (k == "--update-max-interval") {
      if (!num("--update-max-interval")) return 2;
      a.update_max_interval = d;
    } else if (k == "--scan-latency") {
      if (!num("--scan-latency")) return 2;
      if (std::abs(d) > 1.0) {
        std::fprintf(stderr, "error: --scan-latency: must be in [-1, 1] s, got %s\n", v);
        return 2;
      }
      a.scan_latency = d;
    } else if (k == "--map-no-return") {
      if (!num("--map-no-return")) return 2;
      if (d < 0.0) {
        std::fprintf(stderr, "error: --map-no-return: must be >= 0, got %s\n", v);
        return 2;
      }
      a.map_no_return = d;
    } else if (k == "--map-prob-miss") {
      if (!num("--map-prob-miss")) return 2;
      if (!(d > 0.0 && d < 0.5)) {
        std::fprintf(stderr, "error: --map-prob-miss: must be in (0, 0.5), got %s\n", v);
        return 2;
      }
      a.map_prob_miss = d;
    } else if (k == "--map-resolution") {
      if (!num("--map-resolution") || !(d > 0.0)) return 2;
      a.map_resolution = d;
    } else if (k == "--z-rand") {
      if (!num("--z-rand")) return 2;
      if (!(d > 0.0 && d < 1.0)) {
        std::fprintf(stderr, "error: --z-rand: must be in (0, 1), got %s\n", v);
        return 2;
      }
      a.z_rand = d;
    } else if (k == "--max-distance") {
      if (!num("--max-distance")) return 2;
      if (!(d > 0.0)) {
        std::fprintf(stderr, "error: --max-distance: must be > 0, got %s\n", v);
        return 2;
      }
      a.max_distance = d;
    } else if (k == "--beam-skip") {
      if (!num("--beam-skip")) return 2;
      if (d < 0.0) {
        std::fprintf(stderr, "error: --beam-skip: must be >= 0, got %s\n", v);
        return 2;
      }
      a.beam_skip = d;
    } else if (k == "--refine-beams") {
      if (!num("--refine-beams")) return 2;
      if (d < 0.0) {
        std::fprintf(stderr, "error: --refine-beams: must be >= 0, got %s\n", v);
        return 2;
      }
      a.refine_beams = static_cast<int>(d);
    } else if (k == "--refine-shift") {
      if (std::sscanf(v, "%lf,%lf", &a.refine_shift[0], &a.refine_shift[1]) != 2) {
        std::fprintf(stderr, "error: --refine-shift: expected xy,theta, got '%s'\n", v);
        return 2;
      }
    } else if (k == "--refine-prior") {
      if (std::strcmp(v, "on") == 0)
        a.refine_prior = true;
      else if (std::strcmp(v, "off") == 0)
        a.refine_prior = false;
      else if (std::sscanf(v, "%lf,%lf", &a.refine_prior_std[0], &a.refine_prior_std[1]) == 2)
        a.refine_prior = true;
      else {
        std::fprintf(stderr,
                     "error: --refine-prior: expected on, off or xy_std,theta_std, got '%s'\n", v);
        return 2;
      }
    } else if (k == "--ess") {
      if (!num("--ess")) return 2;
      a.ess = d;
    } else if (k == "--candidates") {
      if (!num("--candidates") || d < 1) return 2;
      a.candidates = static_cast<int>(d);
    } else if (k == "--temper") {
      if (!num("--temper")) return 2;
      a.temper = d;
    } else if (k == "--sensor-reset") {
      if (!num("--sensor-reset")) return 2;
      a.sensor_reset = d;
    } else if (k == "--judge-reference") {
      if (std::strcmp(v, "checked") == 0)
        a.checked_reference = true;
      else if (std::strcmp(v, "dense") == 0)
        a.checked_reference = false;
      else {
        std::fprintf(stderr, "error: --judge-reference: expected checked or dense, got '%s'\n", v);
        return 2;
      }
    } else if (k == "--trace") {
      if (!num("--trace")) return 2;
      a.trace = static_cast<int>(d);
    } else if (k == "--mode-theta-bins") {
      if (!num("--mode-theta-bins") || d < 1) return 2;
      a.mode_theta_bins = static_cast<int>(d);
    } else if (k == "--localized-second") {
      if (!num("--localized-second")) return 2;
      a.localized_second = d;
    } else if (k == "--localized-inliers") {
      if (!num("--localized-inliers")) return 2;
      a.localized_inliers = d;
    } else if (k == "--min-obstacle-distance") {
      if (!num("--min-obstacle-distance")) return 2;
      a.min_obstacle_distance = d;
    } else if (k == "--recovery") {
      if (std::sscanf(v, "%lf,%lf,%lf", &a.recovery[0], &a.recovery[1], &a.recovery[2]) != 3) {
        std::fprintf(stderr, "error: --recovery: expected alpha_slow,alpha_fast,ratio, got '%s'\n",
                     v);
        return 2;
      }
    } else if (k == "--alphas") {
      if (std::sscanf(v, "%lf,%lf,%lf,%lf", &a.alphas[0], &a.alphas[1], &a.alphas[2],
                      &a.alphas[3]) != 4) {
        std::fprintf(stderr, "error: --alphas: expected a1,a2,a3,a4, got '%s'\n", v);
        return 2;
      }
    } else {
      std::fprintf(stderr, "error: unknown option %s (see --help)\n", k.c_str());
      return 2;
    }
  }
  if (a.raw.empty() || a.corrected.empty()) {
    std::fprintf(stderr, "error: --raw and --corrected are required (see --help)\n");
    return 2;
  }
  if (a.mode != "track" && a.mode != "global" && a.mode != "kidnap" && a.mode != "all") {
    std::fprintf(stderr, "error: --mode: expected track|global|kidnap|all, got '%s'\n",
                 a.mode.c_str());
    return 2;
  }
  if (a.peer != "ours" && a.peer != "mrpt" && a.peer != "mrpt-thrun-as-shipped" &&
      a.peer != "mrpt-thrun-mrpt-noise" && a.peer != "mrpt-gaussian") {
    std::fprintf(stderr,
                 "error: --peer: expected "
                 "ours|mrpt|mrpt-thrun-as-shipped|mrpt-thrun-mrpt-noise|mrpt-gaussian, "
                 "got '%s'\n",
                 a.peer.c_str());
    return 2;
  }
  if (a.peer != "ours") {
#ifndef SEXTANT_WITH_MRPT
    std::fprintf(
        stderr,
        "error: --peer %s: this build has no MRPT peer (configure with -DSEXTANT_WITH_MRPT=ON)\n",
        a.peer.c_str());
    return 2;
#endif
    if (a.mode != "track") {
      std::fprintf(stderr, "error: --peer %s: only --mode track\n", a.peer.c_str());
      return 2;
    }
    if (a.odometry != "flaser" || a.scan_latency != 0.0 || a.model != "lf") {
      std::fprintf(stderr,
                   "error: --peer %s: only --odometry flaser, --scan-latency 0, --model lf\n",
                   a.peer.c_str());
      return 2;
    }
  }
  if (a.model != "lf" && a.model != "mc") {
    std::fprintf(stderr, "error: --model: expected lf|mc, got '%s'\n", a.model.c_str());
    return 2;
  }
  if (a.signal != "inlier" && a.signal != "likelihood") {
    std::fprintf(stderr, "error: --recovery-signal: expected inlier|likelihood, got '%s'\n",
                 a.signal.c_str());
    return 2;
  }
  if (a.repair != "on" && a.repair != "off") {
    std::fprintf(stderr, "error: --odometry-repair: expected on|off, got '%s'\n", a.repair.c_str());
    return 2;
  }
  if (a.stamp_repair != "on" && a.stamp_repair != "off") {
    std::fprintf(stderr, "error: --stamp-repair: expected on|off, got '%s'\n",
                 a.stamp_repair.c_str());
    return 2;
  }
  if (a.odometry != "odom" && a.odometry != "flaser") {
    std::fprintf(stderr, "error: --odometry: expected odom|flaser, got '%s'\n", a.odometry.c_str());
    return 2;
  }
  return 0;
}

te::OfflineOptions base_options(const Args& a, int default_particles) {
  te::OfflineOptions o;
  pf::ParticleFilterConfig& c = o.filter;
  c.max_particles = a.particles > 0 ? a.particles : default_particles;
  c.min_particles = std::min(a.min_particles, c.max_particles);
  c.max_beams = a.beams;
  c.measurement.kind = a.model == "mc" ? pf::MeasurementModelKind::kMapCorrelation
                                       : pf::MeasurementModelKind::kLikelihoodField;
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
  c.seed = a.seed;
  c.alpha_slow = a.recovery[0];
  c.alpha_fast = a.recovery[1];
  c.recovery_ratio = a.recovery[2];
  c.recovery_signal = a.signal == "likelihood" ? pf::RecoverySignal::kAverageLikelihood
                                               : pf::RecoverySignal::kInlierFraction;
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
  te::OfflineOptions o = base_options(a, 5000);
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
      o.filter.max_particles, o.filter.max_beams, a.model.c_str());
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
  const int trials = a.trials > 0 ? a.trials : 50;
  std::vector<int> settled;
  std::vector<FalseLocalized> wrong;
  const std::size_t horizon = te::kGlobalTrialUpdates;
  for (std::size_t k = 0; const std::size_t start : te::global_start_scans(run, trials, a.seed)) {
    const te::OfflineOptions o =
        te::global_trial(base_options(a, 20000), start, a.seed * 1000 + k++);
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
              trials, a.particles > 0 ? a.particles : 20000, a.beams, horizon);
  print_distribution("converged (<0.3 m, <10 deg, and stays)", settled, 30);
  print_distribution("converged by the last of the updates", settled, static_cast<int>(horizon));
  print_false_localized(wrong);
  return 0;
}

int run_kidnap(const Args& a, const te::RadishRun& run, const pf::GridView& view) {
  const int trials = a.trials > 0 ? a.trials : 20;
  std::vector<int> settled;
  std::vector<FalseLocalized> wrong;
  for (std::size_t k = 0; const std::size_t start : te::kidnap_start_scans(run, trials, a.seed)) {
    const te::OfflineOptions o =
        te::kidnap_trial(base_options(a, 20000), run, start, a.seed * 2000 + k++);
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
  if (int rc = parse_args(argc, argv, a); rc != 0) return rc;
  std::fprintf(stderr, "loading %s and %s ...\n", a.raw.c_str(), a.corrected.c_str());
  te::RadishRun run;
  if (std::string err =
          te::load_radish_run(a.raw, a.corrected, run, a.repair == "on", a.stamp_repair == "on");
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
               a.repair.c_str(), run.repair.odom_mirrored, run.repair.scans_mirrored);
  std::fprintf(stderr,
               "stamp repair %s: %zu stamps, %zu below 0.1 s -> %s; %zu repaired; backwards in "
               "file order %zu -> %zu\n",
               a.stamp_repair.c_str(), run.stamps.stamps, run.stamps.below_100ms,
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
    if (a.map_no_return >= 0.0) mo.no_return_free_range = a.map_no_return;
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
