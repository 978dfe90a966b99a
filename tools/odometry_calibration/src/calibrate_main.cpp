// sextant-odometry-calibrate: wheel radii and track width of a differential-drive base by
// least squares against a reference motion (wheel_calibration.hpp). Prints the values with
// their standard deviations as sextant-odometry parameters.
#include <cstdio>
#include <string>
#include <vector>

#include "sextant/io/params.hpp"
#include "sextant/odometry_calibration/breezyslam_log.hpp"
#include "sextant/odometry_calibration/calibration_inputs.hpp"
#include "sextant/odometry_calibration/wheel_calibration.hpp"

namespace oc = sextant::odometry_calibration;

namespace {

struct Config {
  std::string lcm_log;     // WHEEL_TICKS + reference pose2d_t (e.g. sextant-sim GROUND_TRUTH)
  std::string breezyslam;  // BreezySLAM .dat: ticks + scans, reference = ICP
  std::string ticks_channel = "WHEEL_TICKS";
  std::string reference_channel = "GROUND_TRUTH";
  oc::CalibrationOptions calib;
  oc::IcpReferenceOptions icp;
};

int fail(int code, const std::string& msg) {
  std::fprintf(stderr, "sextant-odometry-calibrate: %s\n", msg.c_str());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  sextant::io::ParamTable p;
  p.add("lcm-log", "LCM event log with wheel_ticks_t and a reference pose2d_t of the base",
        &cfg.lcm_log);
  p.add("breezyslam", "BreezySLAM log (ticks + URG-04LX scans); reference = scan matching",
        &cfg.breezyslam);
  p.add_channel("ticks-channel", "wheel_ticks_t channel (--lcm-log)", &cfg.ticks_channel);
  p.add_channel("reference-channel", "reference pose2d_t channel (--lcm-log)",
                &cfg.reference_channel);
  p.add("ticks-per-revolution", "encoder counts per wheel revolution",
        &cfg.calib.ticks_per_revolution, 1e-3, 1e12);
  p.add("segment-seconds", "length of one least-squares segment [s]", &cfg.calib.segment_seconds,
        1e-3, 1e6);
  p.add("laser-x", "laser ahead of the wheel axle [m] (--breezyslam)", &cfg.icp.laser_x, -10.0,
        10.0);
  p.add("nominal-wheel-radius", "wheel radius for the ICP's initial guess [m] (--breezyslam)",
        &cfg.icp.wheel_radius, 1e-4, 10.0);
  p.add("nominal-track-width", "track width for the ICP's initial guess [m] (--breezyslam)",
        &cfg.icp.track_width, 1e-3, 100.0);
  const auto cl = sextant::io::parse_command_line(p, argc, argv);
  if (cl.help) {
    std::printf(
        "Usage: sextant-odometry-calibrate (--lcm-log FILE | --breezyslam FILE) [--key=value "
        "...]\n\n"
        "Estimates left/right wheel radii and the track width of a differential-drive base by\n"
        "linear least squares (Antonelli et al., IEEE T-RO 2005) from encoder counts and a\n"
        "reference motion: ground truth in an LCM log, or scan matching of a BreezySLAM log.\n\n"
        "Parameters:\n%s",
        p.help().c_str());
    return 0;
  }
  if (!cl.error.empty()) return fail(2, cl.error);
  if (cfg.lcm_log.empty() == cfg.breezyslam.empty())
    return fail(2, "give exactly one of --lcm-log and --breezyslam (see --help)");

  std::vector<oc::CalibrationSample> samples;
  if (!cfg.lcm_log.empty()) {
    if (auto e = oc::samples_from_lcm_log(cfg.lcm_log, cfg.ticks_channel, cfg.reference_channel,
                                          samples);
        !e.empty())
      return fail(2, e);
    std::printf("# %s: %zu samples (%s paired with %s)\n", cfg.lcm_log.c_str(), samples.size(),
                cfg.ticks_channel.c_str(), cfg.reference_channel.c_str());
  } else {
    std::vector<oc::BreezySlamRecord> records;
    if (auto e = oc::read_breezyslam_log(cfg.breezyslam, records); !e.empty()) return fail(2, e);
    cfg.icp.ticks_per_revolution = cfg.calib.ticks_per_revolution;
    int registered = 0;
    if (auto e = oc::samples_from_breezyslam(records, cfg.icp, samples, registered); !e.empty())
      return fail(2, cfg.breezyslam + ": " + e);
    std::printf("# %s: %zu scans, %d registered by ICP (reference)\n", cfg.breezyslam.c_str(),
                records.size(), registered);
  }
  oc::CalibrationResult r;
  if (auto e = oc::calibrate(samples, cfg.calib, r); !e.empty()) return fail(1, e);
  std::printf("# %d segments of %g s; residual rms: heading %.4f rad, position %.4f m\n",
              r.segments, cfg.calib.segment_seconds, r.heading_rms, r.position_rms);
  std::printf("ticks_per_revolution = %g\n", cfg.calib.ticks_per_revolution);
  std::printf("left_wheel_radius = %.6f  # +- %.6f m (1 sigma)\n", r.left_wheel_radius,
              r.left_wheel_radius_sigma);
  std::printf("right_wheel_radius = %.6f  # +- %.6f m\n", r.right_wheel_radius,
              r.right_wheel_radius_sigma);
  std::printf("track_width = %.6f  # +- %.6f m\n", r.track_width, r.track_width_sigma);
  return 0;
}
