#include "sextant/occupancy_grid/grid_config.hpp"

#include <cmath>
#include <string>

namespace sextant::occupancy_grid {
namespace {
bool open_unit(double p) { return std::isfinite(p) && p > 0.0 && p < 1.0; }
}  // namespace

std::string GridConfig::validate() const {
  if (!(std::isfinite(resolution) && resolution > 0.0)) return "resolution must be > 0";
  if (!std::isfinite(origin_x)) return "origin_x must be finite";
  if (!std::isfinite(origin_y)) return "origin_y must be finite";
  if (width <= 0) return "width must be > 0";
  if (height <= 0) return "height must be > 0";
  if (width > (1 << 20)) return "width must be <= 2^20";
  if (height > (1 << 20)) return "height must be <= 2^20";
  if (static_cast<long long>(width) * height >= (1LL << 31)) return "width*height must be < 2^31";
  if (!open_unit(prob_hit) || prob_hit <= 0.5) return "prob_hit must be in (0.5, 1)";
  if (!open_unit(prob_miss) || prob_miss >= 0.5) return "prob_miss must be in (0, 0.5)";
  if (!open_unit(clamp_min)) return "clamp_min must be in (0, 1)";
  if (!open_unit(clamp_max) || clamp_max <= clamp_min) return "clamp_max must be in (clamp_min, 1)";
  if (!open_unit(prior) || prior < clamp_min || prior > clamp_max)
    return "prior must be in [clamp_min, clamp_max]";
  if (!open_unit(occupied_threshold)) return "occupied_threshold must be in (0, 1)";
  // 14-bit storage in 1e-3 units: |logit| must stay below 8.19 (p in [0.00028, 0.99972]).
  if (std::abs(std::log(clamp_max / (1.0 - clamp_max))) > 8.0)
    return "clamp_max must be <= 0.9996 (14-bit log-odds)";
  if (std::abs(std::log(clamp_min / (1.0 - clamp_min))) > 8.0)
    return "clamp_min must be >= 0.0004 (14-bit log-odds)";
  if (!(prob_miss < prior && prior < prob_hit)) return "prior must be in (prob_miss, prob_hit)";
  // The miss update runs in 16 bits (free_run_update.hpp): its increment, like the log-odds,
  // stays within 8 (one miss from 0.5 then reaches p = 0.0003 at most).
  if (std::log(prob_miss / (1.0 - prob_miss)) - std::log(prior / (1.0 - prior)) < -8.0)
    return "prob_miss must be >= prior / (prior + (1 - prior) e^8) (log-odds increment >= -8)";
  if (!(std::isfinite(max_range) && max_range > 0.0)) return "max_range must be > 0";
  if (max_range / resolution > 1.0e6) return "max_range/resolution must be <= 1e6 cells";
  if (!std::isfinite(no_return_free_range)) return "no_return_free_range must be finite";
  if (!(std::isfinite(min_range) && min_range >= 0.0 && min_range < max_range))
    return "min_range must be in [0, max_range)";
  if (!std::isfinite(sensor_x)) return "sensor_x must be finite";
  if (!std::isfinite(sensor_y)) return "sensor_y must be finite";
  if (!std::isfinite(sensor_yaw)) return "sensor_yaw must be finite";
  if (threads < 1 || threads > 4) return "threads must be in [1, 4]";
  if (max_beams <= 0) return "max_beams must be > 0";
  if (!(std::isfinite(max_abs_coordinate) && max_abs_coordinate > 0.0 &&
        max_abs_coordinate <= 1.0e9))
    return "max_abs_coordinate must be in (0, 1e9]";
  return "";
}

}  // namespace sextant::occupancy_grid
