#pragma once
// Configuration of sextant::wheel_odometry::WheelOdometry (differential-drive odometry from
// wheel-encoder counts, optionally fused with a gyro's yaw rate). Units: metres, radians,
// seconds, encoder counts. No random choices: outputs are a pure function of inputs + config.
#include <string>

namespace sextant::wheel_odometry {

struct WheelOdometryConfig {
  // Kinematics. Defaults: the robot of BreezySLAM's logs (../shared/data/other2d/breezyslam,
  // published by the logs' authors: wheel radius 77 mm, half axle 165 mm, 2000 counts per
  // revolution). Calibrate your own base with sextant-odometry-calibrate.
  double ticks_per_revolution = 2000.0;  // [counts] per wheel revolution (after quadrature)
  double left_wheel_radius = 0.077;      // [m]
  double right_wheel_radius = 0.077;     // [m]
  double track_width = 0.33;             // [m] distance between the wheels' contact points

  // Per-wheel noise model (Siegwart, Nourbakhsh & Scaramuzza, "Introduction to Autonomous
  // Mobile Robots", 2nd ed., eq. 5.9): the distance a wheel travelled in one step has variance
  // k * |distance|, independent between wheels and steps, so the variance of a path does not
  // depend on the tick rate. 1e-4 m: a 1 cm (1 %) standard deviation per metre of wheel travel.
  double left_wheel_variance_per_metre = 1e-4;   // [m^2 / m]
  double right_wheel_variance_per_metre = 1e-4;  // [m^2 / m]

  // Gyro fusion (used only when gyro samples are given). Heading increments of wheels and gyro
  // are combined with inverse-variance weights (see wheel_odometry.hpp). The gyro's rate noise
  // is white with this density: the integrated angle over dt has variance density^2 * dt.
  // 1e-3 rad/s/sqrt(Hz) ~ 0.06 deg/s/sqrt(Hz): a MEMS gyro of the ST/Bosch class.
  double gyro_noise_density = 1e-3;  // [rad/s/sqrt(Hz)]
  // Bias: a random walk with this density, estimated while both wheels stand still (a scalar
  // Kalman filter; zero-velocity update). The initial bias is 0 with this standard deviation.
  double gyro_bias_random_walk = 1e-4;    // [rad/s^2/sqrt(Hz)]
  double gyro_initial_bias_sigma = 0.02;  // [rad/s] ~1 deg/s, a MEMS gyro's turn-on bias
  // [s] the bias error is weighted as correlated over this horizon (wheel_odometry.hpp); 10 s:
  // the longer of the two relative-pose-error segments the project scores (1 m, 10 m at ~1 m/s).
  double gyro_bias_horizon = 10.0;
  // A gyro whose last accepted sample is older than this at a tick step is not used for it.
  double gyro_timeout = 0.1;  // [s]

  // Plausibility gate (wheel_odometry.hpp). A wheel's speed over a step above max_wheel_speed
  // rejects the sample; a change from the previous step's speed above max_wheel_acceleration *
  // dt + two counts' worth of speed holds it until the next sample confirms or refutes it. A
  // too-fast sample that the following one confirms (plausible from it) becomes the new
  // reference without its jump being integrated (a counter reset or a re-plugged encoder).
  // 2 m/s and 10 m/s^2 are above what an indoor base does (a Pioneer 3-DX tops at 1.2 m/s; 1 g
  // exceeds tyre traction on a floor) and far below a counter glitch.
  double max_wheel_speed = 2.0;          // [m/s]
  double max_wheel_acceleration = 10.0;  // [m/s^2]
  // Gyro samples: |rate| <= max_yaw_rate and |rate - previous accepted rate| <=
  // max_yaw_acceleration * dt + yaw_rate_noise_step, else rejected as a spike (counted).
  double max_yaw_rate = 10.0;  // [rad/s] a planar base spins far slower
  // [rad/s^2] 200: a velocity-commanded base (and sextant-sim's unicycle) steps its yaw rate
  // by 1 rad/s within one 100 Hz sample; a glitch is orders of magnitude larger.
  double max_yaw_acceleration = 200.0;
  double yaw_rate_noise_step = 0.1;  // [rad/s] allowance for sample noise

  // "" when valid, else an error naming the first bad field.
  [[nodiscard]] std::string validate() const;
};

}  // namespace sextant::wheel_odometry
