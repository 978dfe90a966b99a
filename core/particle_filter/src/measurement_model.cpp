#include "sextant/particle_filter/measurement_model.hpp"

#include <cmath>
#include <stdexcept>

#include "sextant/particle_filter/distance_transform.hpp"

namespace sextant::particle_filter {

std::string MeasurementModelConfig::validate() const {
  if (!(z_hit >= 0.0) || !(z_rand >= 0.0) || !(z_hit + z_rand > 0.0)) return "measurement.z_hit/z_rand: must be >= 0 with a positive sum";
  if (!(z_rand > 0.0)) return "measurement.z_rand: must be > 0 (keeps every beam's log-likelihood finite)";
  if (!(sigma_hit > 0.0) || !std::isfinite(sigma_hit)) return "measurement.sigma_hit: must be > 0";
  if (!(max_distance > 0.0) || !std::isfinite(max_distance)) return "measurement.max_distance: must be > 0";
  if (!(z_range > 0.0) || !std::isfinite(z_range)) return "measurement.z_range: must be > 0";
  // The fixed-point table holds |log p| < 32 nats.
  if (!(z_rand / z_range > 1e-13)) return "measurement.z_rand: z_rand / z_range must exceed 1e-13";
  if (!(sigma_hit >= 1e-3)) return "measurement.sigma_hit: must be >= 0.001 m";
  if (occupied_threshold < 1 || occupied_threshold > 100) return "measurement.occupied_threshold: must be in [1, 100]";
  if (free_threshold < 0 || free_threshold > occupied_threshold) return "measurement.free_threshold: must be in [0, occupied_threshold]";
  if (free_samples_per_beam < 0 || free_samples_per_beam > 16) return "measurement.free_samples_per_beam: must be in [0, 16]";
  if (!(correlation_exponent_per_beam > 0.0)) return "measurement.correlation_exponent_per_beam: must be > 0";
  if (!(rho_floor > 0.0) || rho_floor >= 1.0) return "measurement.rho_floor: must be in (0, 1)";
  return "";
}

MeasurementModel::MeasurementModel(const MeasurementModelConfig& config, const GridView& map, std::size_t max_beams)
    : config_(config),
      width_(map.width),
      height_(map.height),
      resolution_(map.resolution),
      origin_x_(map.origin_x),
      origin_y_(map.origin_y),
      log_p_outside_(0.0f),
      scaled_x_(max_beams),
      scaled_y_(max_beams) {
  if (const std::string e = config.validate(); !e.empty()) throw std::invalid_argument(e);
  if (!map.valid()) throw std::invalid_argument("map: width, height, resolution must be > 0 and cells non-null");
  const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  std::vector<std::uint8_t> obstacle(n);
  occupancy_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int v = map.cells[i];
    obstacle[i] = v >= config.occupied_threshold ? 1 : 0;
    if (v >= config.occupied_threshold) {
      occupancy_[i] = 1.0f;
    } else if (v >= 0 && v < config.free_threshold) {
      occupancy_[i] = 0.0f;
      free_cells_.push_back(static_cast<std::int32_t>(i));
    } else {
      occupancy_[i] = 0.5f;
    }
  }
  distance_ = squared_distance_transform_2d(obstacle, width_, height_);
  log_p_.resize(n);
  // Table 6.3 line 7: q *= z_hit * prob(dist, sigma_hit) + z_rand / z_max.
  const double norm = 1.0 / (std::sqrt(2.0 * 3.14159265358979323846) * config.sigma_hit);
  const double p_rand = config.z_rand / config.z_range;
  for (std::size_t i = 0; i < n; ++i) {
    const float d = std::sqrt(distance_[i]) * static_cast<float>(resolution_);
    distance_[i] = d;
    const double dc = std::min(static_cast<double>(d), config.max_distance);
    const double p = config.z_hit * norm * std::exp(-0.5 * dc * dc / (config.sigma_hit * config.sigma_hit)) + p_rand;
    log_p_[i] = static_cast<float>(std::log(p));
  }
  log_p_fixed_.resize(n);
  for (std::size_t i = 0; i < n; ++i) log_p_fixed_[i] = static_cast<std::int16_t>(std::lround(log_p_[i] * kLogScale));
  // Outside the map the nearest obstacle is unknown: treat it as at max_distance.
  {
    const double dc = config.max_distance;
    log_p_outside_ = static_cast<float>(
        std::log(config.z_hit * norm * std::exp(-0.5 * dc * dc / (config.sigma_hit * config.sigma_hit)) + p_rand));
    log_p_outside_fixed_ = static_cast<std::int32_t>(std::lround(log_p_outside_ * kLogScale));
  }
}

void MeasurementModel::log_likelihood(std::span<const double> x, std::span<const double> y,
                                      std::span<const double> theta, std::span<const BeamEndpoint> beams,
                                      float laser_x, float laser_y, std::span<double> out) const noexcept {
  if (config_.kind == MeasurementModelKind::kLikelihoodField) {
    likelihood_field(x, y, theta, beams, out);
  } else {
    map_correlation(x, y, theta, beams, laser_x, laser_y, out);
  }
}

void MeasurementModel::likelihood_field(std::span<const double> x, std::span<const double> y,
                                        std::span<const double> theta, std::span<const BeamEndpoint> beams,
                                        std::span<double> out) const noexcept {
  // Hot loop of the filter: beams pre-scaled to cells once per call, the table in fixed point
  // (int16, kLogScale units: exact integer sums, half the cache footprint of float).
  const float inv_res = static_cast<float>(1.0 / resolution_);
  const std::size_t nb = std::min(beams.size(), scaled_x_.size());
  for (std::size_t b = 0; b < nb; ++b) {
    scaled_x_[b] = beams[b].x * inv_res;
    scaled_y_[b] = beams[b].y * inv_res;
  }
  const float* bx = scaled_x_.data();
  const float* by = scaled_y_.data();
  const std::int16_t* table = log_p_fixed_.data();
  const std::int32_t outside = log_p_outside_fixed_;
  const auto w = static_cast<unsigned>(width_), h = static_cast<unsigned>(height_);
  const std::size_t n = out.size();
  for (std::size_t i = 0; i < n; ++i) {
    const float c = static_cast<float>(std::cos(theta[i]));
    const float s = static_cast<float>(std::sin(theta[i]));
    // Grid coordinates of the particle, so each beam needs only a rotation and an add.
    // +1 so that truncation toward zero is floor for every value > -1 (anything below maps to
    // a negative index, out of the map like it should); NaN converts to an out-of-range index.
    const float gx = static_cast<float>((x[i] - origin_x_) / resolution_) + 1.0f;
    const float gy = static_cast<float>((y[i] - origin_y_) / resolution_) + 1.0f;
    std::int32_t sum = 0;
    for (std::size_t b = 0; b < nb; ++b) {
      const float px = gx + c * bx[b] - s * by[b];
      const float py = gy + s * bx[b] + c * by[b];
      const unsigned col = static_cast<unsigned>(static_cast<int>(px) - 1);
      const unsigned row = static_cast<unsigned>(static_cast<int>(py) - 1);
      sum += (col < w && row < h) ? table[static_cast<std::size_t>(row) * w + col] : outside;
    }
    out[i] = static_cast<double>(sum) / kLogScale;
  }
}

void MeasurementModel::map_correlation(std::span<const double> x, std::span<const double> y,
                                       std::span<const double> theta, std::span<const BeamEndpoint> beams,
                                       float laser_x, float laser_y, std::span<double> out) const noexcept {
  const float inv_res = static_cast<float>(1.0 / resolution_);
  const int free_samples = config_.free_samples_per_beam;
  const std::size_t n = out.size();
  const double exponent = config_.correlation_exponent_per_beam * static_cast<double>(beams.size());
  const float fw = static_cast<float>(width_), fh = static_cast<float>(height_);
  auto occupancy_at = [&](float px, float py) -> double {
    if (px >= 0.0f && py >= 0.0f && px < fw && py < fh) {  // truncation == floor here
      return occupancy_[static_cast<std::size_t>(py) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(px)];
    }
    return 0.5;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const float c = static_cast<float>(std::cos(theta[i]));
    const float s = static_cast<float>(std::sin(theta[i]));
    const float gx = static_cast<float>((x[i] - origin_x_) / resolution_);
    const float gy = static_cast<float>((y[i] - origin_y_) / resolution_);
    const float lx = gx + (c * laser_x - s * laser_y) * inv_res;
    const float ly = gy + (s * laser_x + c * laser_y) * inv_res;
    double sum_m = 0.0, sum_m2 = 0.0, sum_ml = 0.0, sum_l = 0.0, count = 0.0;
    for (const BeamEndpoint& b : beams) {
      const float px = gx + (c * b.x - s * b.y) * inv_res;
      const float py = gy + (s * b.x + c * b.y) * inv_res;
      const double m_end = occupancy_at(px, py);
      sum_m += m_end;
      sum_m2 += m_end * m_end;
      sum_ml += m_end;  // local map value 1 at the endpoint
      sum_l += 1.0;
      count += 1.0;
      for (int k = 1; k <= free_samples; ++k) {
        const float f = static_cast<float>(k) / static_cast<float>(free_samples + 1);
        const double m = occupancy_at(lx + f * (px - lx), ly + f * (py - ly));
        sum_m += m;
        sum_m2 += m * m;
        count += 1.0;  // local map value 0: adds nothing to sum_ml, sum_l
      }
    }
    if (count == 0.0) {
      out[i] = 0.0;
      continue;
    }
    // Eq. 6.34 with the common mean m_bar over both maps.
    const double mean = (sum_m + sum_l) / (2.0 * count);
    const double cov = sum_ml - mean * sum_m - mean * sum_l + count * mean * mean;
    const double var_m = sum_m2 - 2.0 * mean * sum_m + count * mean * mean;
    const double var_l = sum_l - 2.0 * mean * sum_l + count * mean * mean;
    const double denom = std::sqrt(std::max(var_m * var_l, 0.0));
    const double rho = denom > 0.0 ? cov / denom : 0.0;
    out[i] = exponent * std::log(std::max(rho, config_.rho_floor));
  }
}

}  // namespace sextant::particle_filter
