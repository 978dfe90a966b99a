#include "sextant/sim/wheel_sensors.hpp"

#include <cmath>

namespace sextant::sim {

namespace {
bool positive(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

std::string WheelEncoderSim::validate() const {
  if (!(positive(rate) && rate <= 10000.0)) return "field 'ticks_rate' must be in (0, 10000] Hz";
  if (!positive(ticks_per_revolution)) return "field 'ticks_per_revolution' must be > 0";
  if (!positive(left_wheel_radius)) return "field 'left_wheel_radius' must be > 0";
  if (!positive(right_wheel_radius)) return "field 'right_wheel_radius' must be > 0";
  if (!positive(track_width)) return "field 'track_width' must be > 0";
  if (counter_bits < 8 || counter_bits > 64) return "field 'counter_bits' must be in [8, 64]";
  if (!(std::isfinite(variance_per_metre) && variance_per_metre >= 0.0))
    return "field 'wheel_variance_per_metre' must be finite and >= 0";
  return "";
}

std::string GyroSim::validate() const {
  if (!(positive(rate) && rate <= 10000.0)) return "field 'imu_rate' must be in (0, 10000] Hz";
  if (!(std::isfinite(bias) && std::abs(bias) <= 1.0))
    return "field 'gyro_bias' must be in [-1, 1] rad/s";
  if (!(std::isfinite(noise_density) && noise_density >= 0.0))
    return "field 'gyro_noise_density' must be finite and >= 0";
  return "";
}

void WheelEncoderModel::advance(double v, double omega, double dt, RandomStream& rng) noexcept {
  const double half = 0.5 * omega * config_.track_width;
  const double d_l = (v - half) * dt, d_r = (v + half) * dt;
  left_ += d_l;
  right_ += d_r;
  if (config_.variance_per_metre > 0.0) {
    left_ += rng.normal(std::sqrt(config_.variance_per_metre * std::abs(d_l)));
    right_ += rng.normal(std::sqrt(config_.variance_per_metre * std::abs(d_r)));
  }
}

std::int64_t WheelEncoderModel::report(double travel, double radius) const noexcept {
  const auto count = static_cast<std::int64_t>(
      std::floor(travel / (2.0 * M_PI * radius) * config_.ticks_per_revolution));
  if (config_.counter_bits >= 64) return count;
  const std::uint64_t mask = (std::uint64_t{1} << config_.counter_bits) - 1;
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(count) & mask);
}

std::int64_t WheelEncoderModel::left_count() const noexcept {
  return report(left_, config_.left_wheel_radius);
}
std::int64_t WheelEncoderModel::right_count() const noexcept {
  return report(right_, config_.right_wheel_radius);
}

}  // namespace sextant::sim
