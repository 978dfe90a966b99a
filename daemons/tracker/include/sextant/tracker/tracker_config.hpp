#pragma once
// The tracker daemon's configuration: channels, the colour model file, the detector's and the
// tracker's configs with the daemon's pixel-space defaults (the cores' own defaults are generic
// or metric). main.cpp's parameter table exposes these fields (and checks the channel names); tests
// build the same config.
#include <string>

#include "sextant/ball_detector/ball_detector.hpp"
#include "sextant/kalman/ball_tracker.hpp"

namespace sextant::tracker {

struct TrackerConfig {
  std::string camera_in = "CAMERA";  // log player's image-folder channel; "" = off
  std::string detections_in;         // external detector's channel; "" = off
  std::string detections_out = "BALL_DETECTIONS";
  std::string track_out = "BALL_TRACK";
  std::string model;       // colour model file (sextant-train-color)
  double lookahead = 0.1;  // [s] ~3 frames at 30 Hz: what a controller needs
  ball_detector::BallDetectorConfig detector;
  kalman::BallTrackerConfig tracker;

  TrackerConfig() {
    // Smallest blob [px]: the smallest w2/training6 ball is 26 px after the opening (frames 1-9,
    // the colour model's training set, with the model trained at recall 0.999 as in README.md);
    // 20 keeps it with a margin and drops the 6-16 px specks the w1 model marks on frame edges and
    // the robot. 100 (one ball per w1 frame, where balls are 250-640 px) would drop 34 of 91
    // training6 frames and every testing frame (49-100 px).
    detector.min_area = 20;
    // Pixel-space noise (the core's defaults are metric). Quiet mode: q = 20000 px^2/s^3 and
    // sigma = 2 px give mean NIS 1.6 with 90/90 updates gated in on w2/training6 as a single
    // filter (tools/track_render --help).
    tracker.process_noise = 20000.0;
    tracker.measurement_sigma = 2.0;
    tracker.measurement_sigma_range_coeff = 0.0;  // pixel detections: no range growth
    // A new track's velocity is unknown up to the fastest ball seen: 30 px/frame at 30 Hz
    // (w2/training5 frames 4-7) = 900 px/s.
    tracker.initial_velocity_sigma = 900.0;
    // [px] half the 160 px frame width: the IMM coasts 4 frames (0.13 s) before reaching it
    // (tests/tracker_daemon: occlusions on training5); beyond it the gate spans the image.
    tracker.max_position_sigma = 80.0;
    // Manoeuvre mode (IMM): a kick changes the velocity by up to ~900 px/s within one frame
    // (dt = 1/30 s): q_m dt = 900^2 -> q_m = 2.4e7 px^2/s^3; the detected centre of a ball cut
    // by the image edge or blurred steps by up to ~10 px: psd dt = 10^2 -> 3000 px^2/s. The mode
    // switching rates are the core's defaults (fitted on w2 ball.csv).
    tracker.manoeuvre_process_noise = 2.4e7;
    tracker.manoeuvre_position_psd = 3000.0;
    tracker.gate_per_mode = true;
  }

  [[nodiscard]] std::string validate() const {
    if (camera_in.empty() && detections_in.empty())
      return "camera_in: camera_in and detections_in are both off";
    if (!detections_in.empty() && detections_in == detections_out)
      return "detections_in: must differ from detections_out (it would read its own output)";
    if (detections_out == track_out) return "track_out: must differ from detections_out";
    if (!camera_in.empty() && model.empty())
      return "model: required when camera_in is set (see sextant-train-color)";
    if (!(lookahead >= 0.0)) return "lookahead: must be >= 0";
    if (auto e = detector.validate(); !e.empty()) return "detector: " + e;
    if (auto e = tracker.validate(); !e.empty()) return "tracker: " + e;
    return "";
  }
};

}  // namespace sextant::tracker
