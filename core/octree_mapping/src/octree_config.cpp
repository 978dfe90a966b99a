#include "sextant/octree_mapping/octree_config.hpp"

#include <cmath>
#include <string>

namespace sextant::octree_mapping {
namespace {
bool open_unit(double p) { return std::isfinite(p) && p > 0.0 && p < 1.0; }
}  // namespace

std::string OctreeConfig::validate() const {
  if (!(std::isfinite(resolution) && resolution > 0.0)) return "resolution must be > 0";
  if (!open_unit(prob_hit) || prob_hit <= 0.5) return "prob_hit must be in (0.5, 1)";
  if (!open_unit(prob_miss) || prob_miss >= 0.5) return "prob_miss must be in (0, 0.5)";
  if (!open_unit(clamp_min)) return "clamp_min must be in (0, 1)";
  if (!open_unit(clamp_max) || clamp_max <= clamp_min) return "clamp_max must be in (clamp_min, 1)";
  if (!std::isfinite(max_range) || (max_range <= 0.0 && max_range != -1.0))
    return "max_range must be > 0 or -1 (unlimited)";
  if (mode != InsertMode::kExact && mode != InsertMode::kFast)
    return "mode must be kExact or kFast";
  if (threads < 1 || threads > 64) return "threads must be in [1, 64]";
  if (max_points == 0) return "max_points must be > 0";
  if (expected_keys_per_cloud == 0) return "expected_keys_per_cloud must be > 0";
  return "";
}

}  // namespace sextant::octree_mapping
