#pragma once
// The two laser measurement models of the filter, with every table built once at map load.
//
// Likelihood field (Probabilistic Robotics, table 6.3, eq. 6.32-6.33): for a beam endpoint at
// distance d from the nearest occupied cell,
//   p(z) = z_hit * N(d; 0, sigma_hit^2) + z_rand / z_range,       d clamped to max_distance,
// and endpoints outside the map score z_rand / z_range. Max-range readings are the z_max
// component: their probability z_max is the same for every particle, so they are skipped
// (as table 6.3 does) and only counted. The per-cell log p is precomputed, so a beam costs one
// transform and one table read. Distances come from the exact Felzenszwalb-Huttenlocher EDT.
//
// Map correlation (Probabilistic Robotics, section 6.5, eq. 6.34): the scan's local map (1 at
// each endpoint, 0 at `free_samples_per_beam` points evenly along the beam before it) is
// correlated with the map's occupancy (occupied 1, free 0, unknown 0.5) using the common mean;
// log weight = exponent_per_beam * n_beams * log(max(rho, rho_floor)).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sextant/particle_filter/grid_view.hpp"

namespace sextant::particle_filter {

enum class MeasurementModelKind { kLikelihoodField, kMapCorrelation };

struct MeasurementModelConfig {
  MeasurementModelKind kind =
      MeasurementModelKind::kLikelihoodField;  // chosen by the Intel/FR-079 evaluation (README)
  // Mixture weights: ROS amcl defaults laser_z_hit 0.95, laser_z_rand 0.05.
  double z_hit = 0.95;
  double z_rand = 0.05;
  double sigma_hit = 0.07;    // [m] amcl uses 0.2; 0.07 tracked Intel at 5 cm cells best (README)
  double max_distance = 2.0;  // [m] amcl laser_likelihood_max_dist default
  double z_range = 80.0;      // [m] range over which random readings spread (SICK LMS200 max range)
  int occupied_threshold =
      65;                   // cell value >= this is an obstacle (map_server occupied_thresh 0.65)
  int free_threshold = 20;  // cell value in [0, this) is free (map_server free_thresh 0.196)
  int free_samples_per_beam = 2;               // map correlation: free-space points per beam
  double correlation_exponent_per_beam = 0.2;  // map correlation: sharpness (tuned on Intel)
  double rho_floor = 0.01;  // map correlation: lower bound of rho, keeps log finite

  [[nodiscard]] std::string validate() const;
};

// One beam endpoint in the robot (base) frame, and the laser origin it came from.
struct BeamEndpoint {
  float x;  // [m]
  float y;  // [m]
};

class MeasurementModel {
 public:
  // Builds the tables for `map` (copied); scratch for up to max_beams beams per call (more are
  // ignored by the likelihood field). Throws std::invalid_argument on a bad config/map.
  MeasurementModel(const MeasurementModelConfig& config, const GridView& map,
                   std::size_t max_beams = 4096);

  // Fixed-point unit of the hot-loop table: log p is summed as int16 counts of 1/kLogScale nats
  // (|log p| < 32 for any valid config since z_rand > 0 bounds it below by log(z_rand / z_range)).
  static constexpr double kLogScale = 1000.0;

  // Log-likelihood of the beams for each particle pose, written to out[i]. Not thread-safe
  // (scratch). Poses are in the map frame; beams in the base frame; laser origin (ox, oy) in base
  // frame.
  void log_likelihood(std::span<const double> x, std::span<const double> y,
                      std::span<const double> theta, std::span<const BeamEndpoint> beams,
                      float laser_x, float laser_y, std::span<double> out) const noexcept;

  // Distance [m] from the centre of cell (col, row) to the nearest obstacle cell centre (unclamped;
  // +inf if the map has no obstacle).
  [[nodiscard]] float distance_at(int col, int row) const noexcept {
    return distance_[static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
                     static_cast<std::size_t>(col)];
  }
  // Precomputed log p(z) of an endpoint in cell (col, row) (likelihood field).
  [[nodiscard]] float log_hit_at(int col, int row) const noexcept {
    return log_p_[static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
                  static_cast<std::size_t>(col)];
  }
  [[nodiscard]] float log_p_outside() const noexcept { return log_p_outside_; }
  // Indices (row * width + col) of the free cells, for uniform initialisation and injection.
  [[nodiscard]] std::span<const std::int32_t> free_cells() const noexcept { return free_cells_; }
  [[nodiscard]] const MeasurementModelConfig& config() const noexcept { return config_; }
  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }
  [[nodiscard]] double resolution() const noexcept { return resolution_; }
  [[nodiscard]] double origin_x() const noexcept { return origin_x_; }
  [[nodiscard]] double origin_y() const noexcept { return origin_y_; }

 private:
  void likelihood_field(std::span<const double> x, std::span<const double> y,
                        std::span<const double> theta, std::span<const BeamEndpoint> beams,
                        std::span<double> out) const noexcept;
  void map_correlation(std::span<const double> x, std::span<const double> y,
                       std::span<const double> theta, std::span<const BeamEndpoint> beams,
                       float laser_x, float laser_y, std::span<double> out) const noexcept;

  MeasurementModelConfig config_;
  int width_, height_;
  double resolution_, origin_x_, origin_y_;
  std::vector<float> distance_;   // [m] per cell
  std::vector<float> log_p_;      // log p(z) per cell (likelihood field)
  std::vector<float> occupancy_;  // 1 occupied, 0 free, 0.5 unknown (map correlation)
  std::vector<std::int32_t> free_cells_;
  std::vector<std::int16_t> log_p_fixed_;  // log_p_ * kLogScale, rounded
  std::vector<std::int16_t>
      log_p_padded_;  // log_p_fixed_ with a 1-cell border of log_p_outside_fixed_
  float log_p_outside_;
  std::int32_t log_p_outside_fixed_ = 0;
  // Per-call scratch (beams in cell units); mutable: log_likelihood() is logically const.
  mutable std::vector<float> scaled_x_, scaled_y_;
};

}  // namespace sextant::particle_filter
