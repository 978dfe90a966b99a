#include "sextant/sim/lidar_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sextant::sim {

namespace {
bool full_turn(double fov) { return fov >= 2.0 * M_PI - 1e-9; }
constexpr std::uint64_t kLidarStream = 2;
}  // namespace

double LidarConfig::angle_min() const noexcept { return full_turn(fov) ? -M_PI : -fov / 2.0; }

double LidarConfig::angle_increment() const noexcept {
  if (full_turn(fov)) return fov / beams;
  return beams > 1 ? fov / (beams - 1) : 0.0;
}

std::string LidarConfig::validate() const {
  if (beams < 1 || beams > 100000) return "field 'beams' must be in 1..100000";
  if (!(fov > 0.0 && fov <= 2.0 * M_PI + 1e-9)) return "field 'fov' must be in (0, 2 pi]";
  if (!(std::isfinite(range_min) && range_min >= 0.0))
    return "field 'range_min' must be finite and >= 0";
  if (!(std::isfinite(range_max) && range_max > range_min))
    return "field 'range_max' must be finite and > range_min";
  if (!(std::isfinite(sigma) && sigma >= 0.0)) return "field 'sigma' must be finite and >= 0";
  if (!(dropout_prob >= 0.0 && dropout_prob <= 1.0))
    return "field 'dropout_prob' must be in [0, 1]";
  if (!(garbage_prob >= 0.0 && garbage_prob <= 1.0))
    return "field 'garbage_prob' must be in [0, 1]";
  if (!mount.allFinite()) return "field 'mount' must be finite";
  return "";
}

LidarModel::LidarModel(const LidarConfig& config, const grid_raycast::RaycastConfig& raycast,
                       std::uint64_t seed)
    : config_(config), caster_(raycast), rng_(seed, kLidarStream) {}

Eigen::Vector3d LidarModel::sensor_pose(const Eigen::Vector3d& b) const noexcept {
  const double c = std::cos(b.z()), s = std::sin(b.z());
  const Eigen::Vector3d& m = config_.mount;
  return {b.x() + c * m.x() - s * m.y(), b.y() + s * m.x() + c * m.y(), b.z() + m.z()};
}

void LidarModel::scan(const grid_raycast::GridView& map, const Eigen::Vector3d& base,
                      std::span<float> ranges) noexcept {
  const Eigen::Vector3d sp = sensor_pose(base);
  const double a0 = config_.angle_min(), da = config_.angle_increment();
  const float rmax = static_cast<float>(config_.range_max);
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const double u_garbage = rng_.uniform();
    const double u_dropout = rng_.uniform();
    const double noise = rng_.normal(config_.sigma);
    ++counters_.beams;
    if (u_garbage < config_.garbage_prob) {
      ++counters_.garbage;
      const std::uint64_t kind = rng_.below(5);
      constexpr float kValues[4] = {std::numeric_limits<float>::quiet_NaN(),
                                    std::numeric_limits<float>::infinity(), -1.0f, 1e9f};
      ranges[i] =
          kind < 4 ? kValues[kind]
                   : static_cast<float>(config_.range_min +
                                        rng_.uniform() * (config_.range_max - config_.range_min));
      continue;
    }
    if (u_dropout < config_.dropout_prob) {
      ++counters_.dropouts;
      ranges[i] = rmax;
      continue;
    }
    const grid_raycast::RayHit h = caster_.cast(
        map, sp.x(), sp.y(), sp.z() + a0 + static_cast<double>(i) * da, config_.range_max);
    if (!h.hit) {
      ranges[i] = rmax;
      continue;
    }
    ++counters_.hits;
    const float r = static_cast<float>(std::max(0.0, h.range + noise));
    ranges[i] = std::min(r, rmax);
  }
}

}  // namespace sextant::sim
