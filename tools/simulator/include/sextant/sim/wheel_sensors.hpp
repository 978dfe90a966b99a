#pragma once
// Simulated wheel encoders and gyro, driven by the ground-truth unicycle's (v, omega).
//  * Encoders: over each integration sub-step of length dt, the wheels travel
//      d_l = (v - omega b / 2) dt,  d_r = (v + omega b / 2) dt      (b = track_width)
//    plus slip noise ~ N(0, variance_per_metre |d|) per wheel and sub-step (the per-wheel model
//    that core/wheel_odometry assumes). The reported count is floor(travel / (2 pi r) * N) of
//    the cumulative travel, i.e. exact quantisation, as the low counter_bits bits of the count
//    (unsigned for counter_bits < 64), so narrow counters wrap as hardware ones do.
//  * Gyro: yaw rate = the true mean yaw rate over the interval since the previous sample (the
//    first sample: the current omega) + bias + white noise of standard deviation
//    noise_density * sqrt(rate) per sample (rate = sample rate [Hz]).
// Both are off unless enabled (the default log holds neither).
#include <cstdint>
#include <string>

#include "sextant/sim/normal_sampler.hpp"

namespace sextant::sim {

struct WheelEncoderSim {
  bool enabled = false;
  double rate = 50.0;  // [Hz] tick messages
  // The robot of BreezySLAM's logs (also the wheel_odometry core's defaults).
  double ticks_per_revolution = 2000.0;
  double left_wheel_radius = 0.077;   // [m]
  double right_wheel_radius = 0.077;  // [m]
  double track_width = 0.33;          // [m]
  int counter_bits = 32;              // [8, 64]
  double variance_per_metre = 1e-5;   // [m^2/m] slip noise, both wheels (~3 mm per metre)
  [[nodiscard]] std::string validate() const;
};

struct GyroSim {
  bool enabled = false;
  double rate = 100.0;          // [Hz] imu_rates_t messages
  double bias = 0.005;          // [rad/s] constant yaw-rate bias (~0.3 deg/s, a MEMS gyro)
  double noise_density = 1e-3;  // [rad/s/sqrt(Hz)]
  [[nodiscard]] std::string validate() const;
};

class WheelEncoderModel {
 public:
  explicit WheelEncoderModel(const WheelEncoderSim& config) : config_(config) {}
  // One sub-step of the unicycle at (v [m/s], omega [rad/s]) for dt [s].
  void advance(double v, double omega, double dt, RandomStream& rng) noexcept;
  // Cumulative counts as reported (low counter_bits bits).
  [[nodiscard]] std::int64_t left_count() const noexcept;
  [[nodiscard]] std::int64_t right_count() const noexcept;
  [[nodiscard]] double left_travel() const noexcept { return left_; }    // [m] true, with slip
  [[nodiscard]] double right_travel() const noexcept { return right_; }  // [m]

 private:
  [[nodiscard]] std::int64_t report(double travel, double radius) const noexcept;
  WheelEncoderSim config_;
  double left_ = 0.0, right_ = 0.0;
};

}  // namespace sextant::sim
