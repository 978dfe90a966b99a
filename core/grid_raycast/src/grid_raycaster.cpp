#include "sextant/grid_raycast/grid_raycaster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sextant::grid_raycast {

std::string RaycastConfig::validate() const {
  if (occupied_threshold < 1 || occupied_threshold > 100)
    return "field 'occupied_threshold' must be in 1..100, got " +
           std::to_string(occupied_threshold);
  return "";
}

GridRaycaster::GridRaycaster(const RaycastConfig& config)
    : config_(config), config_error_(config.validate()) {
  if (!config_error_.empty()) config_ = RaycastConfig{};
  // One table lookup per visited cell instead of two comparisons.
  for (int b = 0; b < 256; ++b) {
    const auto cell = static_cast<std::int8_t>(static_cast<std::uint8_t>(b));
    blocking_[static_cast<std::size_t>(b)] =
        cell >= config_.occupied_threshold || (cell < 0 && config_.unknown_blocks);
  }
}

RayHit GridRaycaster::cast(const GridView& g, double x, double y, double angle,
                           double max_range) noexcept {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  RayHit out;
  if (g.cells == nullptr || g.width <= 0 || g.height <= 0 || !(g.resolution > 0.0) ||
      !std::isfinite(g.resolution) || !std::isfinite(x) || !std::isfinite(y) ||
      !std::isfinite(angle) || !std::isfinite(max_range) || !(max_range > 0.0)) {
    ++invalid_casts_;
    out.range = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  out.valid = true;
  out.range = max_range;

  // World -> grid frame, in cell units: p_grid = R(-yaw) (p - origin) / res.
  // Most maps are axis-aligned: skip two trigonometric calls then.
  const double c = g.origin_yaw == 0.0 ? 1.0 : std::cos(g.origin_yaw);
  const double s = g.origin_yaw == 0.0 ? 0.0 : std::sin(g.origin_yaw);
  const double dx = x - g.origin_x, dy = y - g.origin_y;
  const double u = (c * dx + s * dy) / g.resolution;
  const double v = (-s * dx + c * dy) / g.resolution;
  const double a = angle - g.origin_yaw;
  const double cx = std::cos(a), cy = std::sin(a);
  const double t_max = max_range / g.resolution;  // ray parameter t is in cells (unit direction)
  const double W = g.width, H = g.height;

  // Clip the ray to the grid rectangle [0,W] x [0,H] (slab method): t in [t_in, t_out].
  double t_in = 0.0, t_out = kInf;
  auto slab = [&](double p, double d, double hi) {
    if (d == 0.0) {
      if (p < 0.0 || p >= hi) t_out = -kInf;  // parallel and outside
      return;
    }
    double t0 = (0.0 - p) / d, t1 = (hi - p) / d;
    if (t0 > t1) std::swap(t0, t1);
    t_in = std::max(t_in, t0);
    t_out = std::min(t_out, t1);
  };
  slab(u, cx, W);
  slab(v, cy, H);
  if (!(t_in < t_out) || t_in > t_max) {
    // Never enters the grid within range: nothing to hit.
    return out;
  }

  // Entry cell; clamping absorbs rounding when the entry point lies on the far border.
  const double u0 = u + t_in * cx, v0 = v + t_in * cy;
  // Clamped as doubles before the cast: far-away starts (|x| ~ 1e300) must not overflow int.
  int i = static_cast<int>(std::clamp(std::floor(u0), 0.0, W - 1.0));
  int j = static_cast<int>(std::clamp(std::floor(v0), 0.0, H - 1.0));

  // Amanatides-Woo: t at which the ray crosses the next vertical (x) / horizontal (y) cell
  // border, and the t advance between successive borders (1/|d| cells).
  const int step_i = cx > 0.0 ? 1 : -1;
  const int step_j = cy > 0.0 ? 1 : -1;
  const double delta_i = cx != 0.0 ? 1.0 / std::abs(cx) : kInf;
  const double delta_j = cy != 0.0 ? 1.0 / std::abs(cy) : kInf;
  double next_i = cx > 0.0 ? t_in + (i + 1 - u0) / cx : (cx < 0.0 ? t_in + (u0 - i) / -cx : kInf);
  double next_j = cy > 0.0 ? t_in + (j + 1 - v0) / cy : (cy < 0.0 ? t_in + (v0 - j) / -cy : kInf);

  // Walk with a linear cell index; only the axis just stepped can leave the grid.
  const std::int8_t* cells = g.cells;
  std::ptrdiff_t idx = static_cast<std::ptrdiff_t>(j) * g.width + i;
  const std::ptrdiff_t didx_j = static_cast<std::ptrdiff_t>(step_j) * g.width;
  double t = t_in;  // entry parameter of the current cell (i, j)
  while (true) {
    if (blocking_[static_cast<std::uint8_t>(cells[idx])]) {
      out.hit = true;
      out.range = t * g.resolution;
      out.col = i;
      out.row = j;
      return out;
    }
    bool outside;
    if (next_i < next_j) {
      t = next_i;
      next_i += delta_i;
      i += step_i;
      idx += step_i;
      outside = static_cast<unsigned>(i) >= static_cast<unsigned>(g.width);
    } else {
      t = next_j;
      next_j += delta_j;
      j += step_j;
      idx += didx_j;
      outside = static_cast<unsigned>(j) >= static_cast<unsigned>(g.height);
    }
    if (t > t_max) return out;  // the next cell starts beyond max range
    if (outside) {
      if (config_.outside_blocks) {
        out.hit = true;
        out.range = t * g.resolution;
      }
      return out;
    }
  }
}

int GridRaycaster::cast_scan(const GridView& grid, const Eigen::Vector3d& pose, double angle_min,
                             double angle_increment, double max_range,
                             std::span<float> ranges) noexcept {
  int hits = 0;
  for (std::size_t b = 0; b < ranges.size(); ++b) {
    const double a = pose.z() + angle_min + static_cast<double>(b) * angle_increment;
    const RayHit h = cast(grid, pose.x(), pose.y(), a, max_range);
    ranges[b] = static_cast<float>(h.range);
    hits += h.hit ? 1 : 0;
  }
  return hits;
}

}  // namespace sextant::grid_raycast
