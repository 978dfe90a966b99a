#pragma once
// The pixel-space single-filter configuration the ball-tracker tests share.
#include "sextant/kalman/ball_tracker.hpp"

namespace tracker_test {

inline sextant::kalman::BallTrackerConfig pixel_tracker_config() {
  sextant::kalman::BallTrackerConfig c;
  c.process_noise = 1000.0;   // px^2/s^3
  c.measurement_sigma = 1.0;  // px
  c.measurement_sigma_range_coeff = 0.0;
  c.initial_velocity_sigma = 100.0;
  c.max_position_sigma = 50.0;
  return c;
}

}  // namespace tracker_test
