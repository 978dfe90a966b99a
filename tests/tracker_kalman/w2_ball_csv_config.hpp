#pragma once
// BallTracker configuration for the course's w2 ball.csv measurements (metres, Unix-second time
// stamps; ../shared/data/course/w2/training5 and training6): a two-mode IMM of constant-velocity
// filters with a range-dependent, anisotropic measurement noise, and stale repeats skipped.
//
// Every noise, rate and initial-velocity value is the maximum of the innovation (one-step
// predictive) log-likelihood, by Nelder-Mead over the logs of the ten parameters, pooled over
// both files with each file's mean log-likelihood weighted equally (each recording one vote;
// training6 has 89 scored steps, training5 21). tests/tracker_kalman/test_ball_csv.cpp re-checks
// that this point is a local optimum of that objective and that it meets the tracker criteria (beat
// holding and finite differences, mean NIS inside its 95 % interval) on both files;
// test_ball_csv_heldout.cpp reports the cross-file fits. What the data says:
//   - x is the camera's depth axis: its noise grows ~ with range squared (sigma_x = 0.00058 +
//     0.0092 rho^2 m: 0.6 mm at the robot, 2.8 cm at 1.7 m); the lateral y noise stays ~1 mm.
//   - Between manoeuvres the ball rolls at constant velocity (the quiet-mode PSD fit goes to 0).
//   - Manoeuvres (0-based data rows of training6: the kick from rest at 8, the position steps
//     at 10, 23, 36) are
//     frequent and short: onset 5.9/s, end 34/s (mean 29 ms, about one frame), acceleration PSD
//     0.22 m^2/s^3 plus a position random walk of 0.0126 m^2/s.
//   - training6 rows 5-7 (0-based) are bit-identical, right after a 4-frame gap (rows 3-4,
//     133.7 ms): stale detector output, skipped. Frames are otherwise 33.4 ms apart.
#include "sextant/kalman/ball_tracker.hpp"

namespace sextant::kalman {

[[nodiscard]] inline BallTrackerConfig w2_ball_csv_config() noexcept {
  BallTrackerConfig c;
  c.process_noise = 1.074e-9;               // [m^2/s^3] quiet mode (fit -> 0: constant velocity)
  c.manoeuvre_process_noise = 0.2203;       // [m^2/s^3]
  c.manoeuvre_position_psd = 0.01259;       // [m^2/s]
  c.manoeuvre_onset_rate = 5.866;           // [1/s]
  c.manoeuvre_end_rate = 33.94;             // [1/s]
  c.measurement_sigma = 5.785e-4;           // [m] sigma_x at the origin
  c.measurement_sigma_range_coeff = 15.88;  // [1/m^2]
  c.lateral_sigma_ratio = 1.825;            // sigma_y(0) = 1.06 mm
  c.lateral_range_coeff_ratio = 0.009908;   // sigma_y grows 0.16/m^2 (relative)
  c.initial_velocity_sigma = 0.6683;        // [m/s]
  c.skip_repeated_detections = true;
  return c;
}

}  // namespace sextant::kalman
