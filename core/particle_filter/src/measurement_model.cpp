#include "sextant/particle_filter/measurement_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sextant/particle_filter/distance_transform.hpp"

namespace sextant::particle_filter {

std::string MeasurementModelConfig::validate() const {
  if (!(z_hit >= 0.0) || !(z_rand >= 0.0) || !(z_hit + z_rand > 0.0))
    return "measurement.z_hit/z_rand: must be >= 0 with a positive sum";
  if (!(z_rand > 0.0))
    return "measurement.z_rand: must be > 0 (keeps every beam's log-likelihood finite)";
  if (!(sigma_hit > 0.0) || !std::isfinite(sigma_hit)) return "measurement.sigma_hit: must be > 0";
  if (!(max_distance > 0.0) || !std::isfinite(max_distance))
    return "measurement.max_distance: must be > 0";
  if (!(z_range > 0.0) || !std::isfinite(z_range)) return "measurement.z_range: must be > 0";
  // The fixed-point table holds |log p| < 32 nats.
  if (!(z_rand / z_range > 1e-13)) return "measurement.z_rand: z_rand / z_range must exceed 1e-13";
  if (!(sigma_hit >= 1e-3)) return "measurement.sigma_hit: must be >= 0.001 m";
  if (occupied_threshold < 1 || occupied_threshold > 100)
    return "measurement.occupied_threshold: must be in [1, 100]";
  if (free_threshold < 0 || free_threshold > occupied_threshold)
    return "measurement.free_threshold: must be in [0, occupied_threshold]";
  if (free_samples_per_beam < 0 || free_samples_per_beam > 16)
    return "measurement.free_samples_per_beam: must be in [0, 16]";
  if (!(correlation_exponent_per_beam > 0.0))
    return "measurement.correlation_exponent_per_beam: must be > 0";
  if (!(rho_floor > 0.0) || rho_floor >= 1.0) return "measurement.rho_floor: must be in (0, 1)";
  return "";
}

MeasurementModel::MeasurementModel(const MeasurementModelConfig& config, const GridView& map,
                                   std::size_t max_beams)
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
  if (!map.valid())
    throw std::invalid_argument("map: width, height, resolution must be > 0 and cells non-null");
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
    const double p =
        config.z_hit * norm * std::exp(-0.5 * dc * dc / (config.sigma_hit * config.sigma_hit)) +
        p_rand;
    log_p_[i] = static_cast<float>(std::log(p));
  }
  log_p_fixed_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    log_p_fixed_[i] = static_cast<std::int16_t>(std::lround(log_p_[i] * kLogScale));
  // Outside the map the nearest obstacle is unknown: treat it as at max_distance.
  {
    const double dc = config.max_distance;
    log_p_outside_ = static_cast<float>(std::log(
        config.z_hit * norm * std::exp(-0.5 * dc * dc / (config.sigma_hit * config.sigma_hit)) +
        p_rand));
    log_p_outside_fixed_ = static_cast<std::int32_t>(std::lround(log_p_outside_ * kLogScale));
  }
  const auto pw = static_cast<std::size_t>(width_) + 2, ph = static_cast<std::size_t>(height_) + 2;
  log_p_padded_.assign(pw * ph, static_cast<std::int16_t>(log_p_outside_fixed_));
  for (std::size_t r = 0; r < static_cast<std::size_t>(height_); ++r) {
    std::copy_n(
        log_p_fixed_.begin() + static_cast<std::ptrdiff_t>(r * static_cast<std::size_t>(width_)),
        static_cast<std::size_t>(width_),
        log_p_padded_.begin() + static_cast<std::ptrdiff_t>((r + 1) * pw + 1));
  }
}

void MeasurementModel::log_likelihood(std::span<const double> x, std::span<const double> y,
                                      std::span<const double> theta,
                                      std::span<const BeamEndpoint> beams, float laser_x,
                                      float laser_y, std::span<double> out) const noexcept {
  if (config_.kind == MeasurementModelKind::kLikelihoodField) {
    likelihood_field(x, y, theta, beams, out);
  } else {
    map_correlation(x, y, theta, beams, laser_x, laser_y, out);
  }
}

namespace {

// The likelihood-field sum over beams for each particle, 16 particles per block: the lane loop
// (rotation, translation, clamp, index) vectorises, the table reads are gathers. Built twice
// (GCC function multi-versioning, picked at load time by the CPU): AVX2 (8 floats and a
// hardware gather per instruction) and the x86-64 baseline (SSE2). No FMA in either, so both
// give bit-identical sums. Measured 10 ms (SSE2) / 7.4 ms (AVX2) for 20,000 particles x 180
// beams, against 18 ms for a per-particle loop with a bounds branch (bench_localizer).
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__)) && !defined(__clang__)
#define SEXTANT_LF_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define SEXTANT_LF_CLONES
#endif

struct FieldGeometry {
  const std::int16_t* table;  // padded (width + 2) x (height + 2), row-major
  int padded_width;
  float max_x, max_y;  // width + 1, height + 1: the far border
  double origin_x, origin_y, resolution;
};

SEXTANT_LF_CLONES void likelihood_field_sums(const FieldGeometry& g, const double* x,
                                             const double* y, const double* theta, std::size_t n,
                                             const float* bx, const float* by, std::size_t nb,
                                             double scale, double* out) noexcept {
  constexpr std::size_t kLanes = 16;
  float gx[kLanes], gy[kLanes], c[kLanes], s[kLanes];
  std::int32_t sum[kLanes];
  for (std::size_t i0 = 0; i0 < n; i0 += kLanes) {
    const std::size_t lanes = std::min(kLanes, n - i0);
    for (std::size_t l = 0; l < kLanes; ++l) {
      // Short last block: repeat the last particle (its sum is not written).
      const std::size_t i = i0 + std::min(l, lanes - 1);
      c[l] = static_cast<float>(std::cos(theta[i]));
      s[l] = static_cast<float>(std::sin(theta[i]));
      // Padded grid coordinates (+1: map cell (col, row) is padded cell (col + 1, row + 1)).
      gx[l] = static_cast<float>((x[i] - g.origin_x) / g.resolution) + 1.0f;
      gy[l] = static_cast<float>((y[i] - g.origin_y) / g.resolution) + 1.0f;
      sum[l] = 0;
    }
    for (std::size_t b = 0; b < nb; ++b) {
      const float ex = bx[b], ey = by[b];
      std::int32_t idx[kLanes];
      for (std::size_t l = 0; l < kLanes; ++l) {
        // Clamped into [0, width + 1]: everything off the map lands on the border, which holds
        // the outside value; std::max(0, NaN) is 0, so a NaN pose reads the border too.
        const float px = std::min(std::max(0.0f, gx[l] + c[l] * ex - s[l] * ey), g.max_x);
        const float py = std::min(std::max(0.0f, gy[l] + s[l] * ex + c[l] * ey), g.max_y);
        idx[l] = static_cast<std::int32_t>(py) * g.padded_width + static_cast<std::int32_t>(px);
      }
      for (std::size_t l = 0; l < kLanes; ++l) sum[l] += g.table[idx[l]];
    }
    for (std::size_t l = 0; l < lanes; ++l) out[i0 + l] = static_cast<double>(sum[l]) / scale;
  }
}

}  // namespace

void MeasurementModel::likelihood_field(std::span<const double> x, std::span<const double> y,
                                        std::span<const double> theta,
                                        std::span<const BeamEndpoint> beams,
                                        std::span<double> out) const noexcept {
  // Hot loop of the filter: beams pre-scaled to cells once per call, the table in fixed point
  // (int16, kLogScale units: exact integer sums, half the cache footprint of float) with a
  // one-cell border holding the outside value, so endpoints are clamped instead of
  // bounds-checked (no branch in the lane loop).
  const float inv_res = static_cast<float>(1.0 / resolution_);
  const std::size_t nb = std::min(beams.size(), scaled_x_.size());
  for (std::size_t b = 0; b < nb; ++b) {
    scaled_x_[b] = beams[b].x * inv_res;
    scaled_y_[b] = beams[b].y * inv_res;
  }
  const FieldGeometry g{log_p_padded_.data(),
                        width_ + 2,
                        static_cast<float>(width_ + 1),
                        static_cast<float>(height_ + 1),
                        origin_x_,
                        origin_y_,
                        resolution_};
  likelihood_field_sums(g, x.data(), y.data(), theta.data(), out.size(), scaled_x_.data(),
                        scaled_y_.data(), nb, kLogScale, out.data());
}

void MeasurementModel::map_correlation(std::span<const double> x, std::span<const double> y,
                                       std::span<const double> theta,
                                       std::span<const BeamEndpoint> beams, float laser_x,
                                       float laser_y, std::span<double> out) const noexcept {
  const float inv_res = static_cast<float>(1.0 / resolution_);
  const int free_samples = config_.free_samples_per_beam;
  const std::size_t n = out.size();
  const double exponent = config_.correlation_exponent_per_beam * static_cast<double>(beams.size());
  const float fw = static_cast<float>(width_), fh = static_cast<float>(height_);
  auto occupancy_at = [&](float px, float py) -> double {
    if (px >= 0.0f && py >= 0.0f && px < fw && py < fh) {  // truncation == floor here
      return occupancy_[static_cast<std::size_t>(py) * static_cast<std::size_t>(width_) +
                        static_cast<std::size_t>(px)];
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
