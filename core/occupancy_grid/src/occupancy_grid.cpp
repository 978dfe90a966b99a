#include "sextant/occupancy_grid/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sextant/occupancy_grid/bresenham.hpp"
#include "sextant/occupancy_grid/grid_dda.hpp"

namespace sextant::occupancy_grid {
namespace {

double logit(double p) { return std::log(p / (1.0 - p)); }

std::int16_t quantise(double log_odds) {
  return static_cast<std::int16_t>(std::lround(log_odds * static_cast<double>(kLogOddsScale)));
}

// One log-odds update (eq. 9.7 with clamping) of a packed cell, applied only if the cell was not
// yet updated by this scan. Working on the packed word: (w | 3) sets observed + touched, adding
// inc << 2 leaves those bits alone, and the clamp bound carries the same low bits, so a single
// max (misses) or min (hits) clamps. Branch-free with masks (compilers otherwise emit a branch
// on `fresh`, which is unpredictable near the sensor where beams overlap).
// `fresh_mask` is -1 when the cell was updated now, 0 when it had been already.
// `flags` is 3 in once-per-scan mode, 2 (observed only, touched bit never set) otherwise, and
// `bound4` carries the same low bits.
template <bool kHit>
inline std::int32_t update_cell(std::int32_t w, std::int32_t inc4, std::int32_t bound4,
                                std::int32_t flags, std::int32_t& fresh_mask) noexcept {
  const std::int32_t moved = (w | flags) + inc4;
  const std::int32_t nw = kHit ? std::min(moved, bound4) : std::max(moved, bound4);
  fresh_mask = (w & 1) - 1;
  return (nw & fresh_mask) | (w & ~fresh_mask);
}

}  // namespace

OccupancyGrid::OccupancyGrid(const GridConfig& config) : config_(config) {
  const std::string err = config.validate();
  if (!err.empty()) throw std::invalid_argument("GridConfig: " + err);
  const double l0 = logit(config.prior);
  prior_raw_ = quantise(l0);
  hit_inc_ = quantise(logit(config.prob_hit) - l0);
  miss_inc_ = quantise(logit(config.prob_miss) - l0);
  lo_min_ = quantise(logit(config.clamp_min));
  lo_max_ = quantise(logit(config.clamp_max));
  occ_thres_raw_ = quantise(logit(config.occupied_threshold));
  once_ = config.update_once_per_scan;
  // round(100 p) for every storable log-odds value, p = 1 - 1 / (1 + exp(l)).
  percent_lut_.resize(static_cast<std::size_t>(lo_max_ - lo_min_ + 1));
  for (int raw = lo_min_; raw <= lo_max_; ++raw) {
    const double l = raw / static_cast<double>(kLogOddsScale);
    percent_lut_[static_cast<std::size_t>(raw - lo_min_)] =
        static_cast<std::int8_t>(std::lround(100.0 * (1.0 - 1.0 / (1.0 + std::exp(l)))));
  }
  flags_ = once_ ? 3 : 2;
  const std::size_t ncells =
      static_cast<std::size_t>(config.width) * static_cast<std::size_t>(config.height);
  cells_.assign(ncells, static_cast<std::int16_t>(prior_raw_ * 4));
  // Every visit of a scan is logged (once-per-scan mode only) (unconditionally, see trace_free): per beam at most
  // |dc| + |dr| + 1 <= 2 (L/res + 1) + 1 visits.
  const double per_beam = 2.0 * std::ceil(config.max_range / config.resolution) + 6.0;
  touched_.assign(once_ ? static_cast<std::size_t>(per_beam * config.max_beams) : 1u, 0u);
  end_col_.assign(static_cast<std::size_t>(config.max_beams), 0);
  end_row_.assign(static_cast<std::size_t>(config.max_beams), 0);
  end_kind_.assign(static_cast<std::size_t>(config.max_beams), 0);
  if (config.traversal != RayTraversal::kBresenham) {  // sub-cell end points
    end_u_.assign(static_cast<std::size_t>(config.max_beams), 0.0);
    end_v_.assign(static_cast<std::size_t>(config.max_beams), 0.0);
  }
}

bool OccupancyGrid::world_to_cell(double x, double y, int& col, int& row) const noexcept {
  const double fc = std::floor((x - config_.origin_x) / config_.resolution);
  const double fr = std::floor((y - config_.origin_y) / config_.resolution);
  if (!(fc >= 0.0 && fc < config_.width && fr >= 0.0 && fr < config_.height)) return false;
  col = static_cast<int>(fc);
  row = static_cast<int>(fr);
  return true;
}

CellState OccupancyGrid::state(int col, int row) const noexcept {
  const std::int16_t w = cells_[index(col, row)];
  if ((w & kObservedBit) == 0) return CellState::kUnknown;
  return (w >> 2) >= occ_thres_raw_ ? CellState::kOccupied : CellState::kFree;
}

bool OccupancyGrid::export_occupancy(std::span<std::int8_t> out) const noexcept {
  const std::size_t w = static_cast<std::size_t>(config_.width);
  if (out.size() != w * static_cast<std::size_t>(config_.height)) return false;
  const std::int8_t* lut = percent_lut_.data() - lo_min_;  // indexed by raw log-odds
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const std::int16_t v = cells_[i];
    out[i] = (v & kObservedBit) == 0 ? std::int8_t{-1} : lut[v >> 2];
  }
  return true;
}

void OccupancyGrid::set_raw_log_odds(int col, int row, std::int16_t value) noexcept {
  if (col < 0 || row < 0 || col >= config_.width || row >= config_.height) return;
  const std::int16_t v = std::clamp(value, lo_min_, lo_max_);
  cells_[index(col, row)] = static_cast<std::int16_t>(v * 4 + kObservedBit);
}

void OccupancyGrid::clear() noexcept {
  std::fill(cells_.begin(), cells_.end(), static_cast<std::int16_t>(prior_raw_ * 4));
  n_touched_ = 0;
}

// Clears the "updated by this scan" bit of every cell visited (duplicates are harmless).
void OccupancyGrid::clear_touched() noexcept {
  for (std::size_t i = 0; i < n_touched_; ++i)
    cells_[touched_[i]] = static_cast<std::int16_t>(cells_[touched_[i]] & ~kTouchedBit);
  n_touched_ = 0;
}

bool OccupancyGrid::mark_hit(int col, int row, InsertStats& stats) noexcept {
  if (col < 0 || row < 0 || col >= config_.width || row >= config_.height) return false;
  const std::size_t i = index(col, row);
  std::int32_t fresh = 0;
  cells_[i] = static_cast<std::int16_t>(
      update_cell<true>(cells_[i], hit_inc_ * 4, lo_max_ * 4 + flags_, flags_, fresh));
  touched_[n_touched_] = static_cast<std::uint32_t>(i);
  n_touched_ += once_ ? 1u : 0u;
  stats.cells_updated += static_cast<std::uint64_t>(fresh & 1);
  ++stats.cells_traversed;
  return true;
}

bool OccupancyGrid::trace_free(int c0, int r0, int c1, int r1, InsertStats& stats) noexcept {
  const int w = config_.width;
  const int h = config_.height;
  const std::int32_t inc4 = miss_inc_ * 4;
  const std::int32_t flags = flags_;
  const std::int32_t bound4 = lo_min_ * 4 + flags;
  const std::size_t log_step = once_ ? 1u : 0u;
  const bool inside0 = c0 >= 0 && r0 >= 0 && c0 < w && r0 < h;
  const bool inside1 = c1 >= 0 && r1 >= 0 && c1 < w && r1 < h;
  std::int16_t* const base = cells_.data();
  std::uint32_t* const touched = touched_.data();
  std::size_t nt = n_touched_;
  std::uint64_t updated = 0;
  if (inside0 && inside1) {
    // Fast path: the map is convex, so the whole segment is inside; walk linear indices with
    // the Bresenham decision variable (see bresenham.hpp), both steps precomputed.
    const LineSteps s = make_line_steps(c0, r0, c1, r1, w);
    std::ptrdiff_t idx = static_cast<std::ptrdiff_t>(index(c0, r0));
    const std::ptrdiff_t straight = s.major_step;
    const std::ptrdiff_t minor = s.minor_step;
    const std::int32_t e_straight = static_cast<std::int32_t>(s.d_minor2);
    const std::int32_t e_minor = static_cast<std::int32_t>(-s.d_major2);
    std::int32_t err = static_cast<std::int32_t>(s.err0);
    if (!once_) {
      // Classic grid mapping: every visit updates (no per-scan deduplication, no visit log).
      for (int k = 0; k < s.n; ++k) {
        base[idx] = static_cast<std::int16_t>(std::max((base[idx] | 2) + inc4, bound4));
        const std::int32_t step_mask = ~(err >> 31);
        idx += straight + (minor & static_cast<std::ptrdiff_t>(step_mask));
        err += e_straight + (e_minor & step_mask);
      }
      stats.cells_updated += static_cast<std::uint64_t>(s.n);
      stats.cells_traversed += static_cast<std::uint64_t>(s.n);
      return false;
    }
    for (int k = 0; k < s.n; ++k) {
      std::int32_t fresh = 0;
      base[idx] = static_cast<std::int16_t>(update_cell<false>(base[idx], inc4, bound4, flags, fresh));
      // Log every visit at a data-independent address: appending only fresh cells made the
      // store address depend on the cell just loaded, which serialised the loop on load latency
      // (measured 2x slower).
      touched[nt] = static_cast<std::uint32_t>(idx);
      nt += log_step;
      updated -= static_cast<std::uint64_t>(static_cast<std::int64_t>(fresh));
      // Minor step when err >= 0: mask = ~(err >> 31) is -1 then, 0 otherwise.
      const std::int32_t step_mask = ~(err >> 31);
      idx += straight + (minor & static_cast<std::ptrdiff_t>(step_mask));
      err += e_straight + (e_minor & step_mask);
    }
    n_touched_ = nt;
    stats.cells_updated += updated;
    stats.cells_traversed += static_cast<std::uint64_t>(s.n);
    return false;
  }
  // Slow path: part of the segment is outside; visit with bounds checks.
  bool left = false;
  std::uint64_t traversed = 0;
  auto visit = [&](int c, int r) {
    if (c < 0 || r < 0 || c >= w || r >= h) {
      left = true;
      return;
    }
    const std::size_t i = index(c, r);
    std::int32_t fresh = 0;
    base[i] = static_cast<std::int16_t>(update_cell<false>(base[i], inc4, bound4, flags, fresh));
    touched[nt] = static_cast<std::uint32_t>(i);
    nt += log_step;
    updated -= static_cast<std::uint64_t>(static_cast<std::int64_t>(fresh));
    ++traversed;
  };
  bresenham_visit(c0, r0, c1, r1, visit);
  n_touched_ = nt;
  stats.cells_updated += updated;
  stats.cells_traversed += traversed;
  return left;
}

bool OccupancyGrid::trace_free_dda(double u0, double v0, double u1, double v1, int c0, int r0,
                                   int c1, int r1, InsertStats& stats) noexcept {
  const int w = config_.width;
  const int h = config_.height;
  const std::int32_t inc4 = miss_inc_ * 4;
  const std::int32_t flags = flags_;
  const std::int32_t bound4 = lo_min_ * 4 + flags;
  const std::size_t log_step = once_ ? 1u : 0u;
  const bool inside0 = c0 >= 0 && r0 >= 0 && c0 < w && r0 < h;
  const bool inside1 = c1 >= 0 && r1 >= 0 && c1 < w && r1 < h;
  std::int16_t* const base = cells_.data();
  std::uint32_t* const touched = touched_.data();
  std::size_t nt = n_touched_;
  std::uint64_t updated = 0;
  if (inside0 && inside1 && config_.traversal == RayTraversal::kBresenham4) {
    // Fast path, integer 4-connected (bresenham.hpp). A branch on the step direction measured
    // faster than computing it as masks (the pattern along one ray is regular).
    const LineSteps4 s = make_line_steps4(u0, v0, u1, v1, c0, r0, c1, r1, w);
    std::ptrdiff_t idx = static_cast<std::ptrdiff_t>(index(c0, r0));
    const std::ptrdiff_t sx = s.x_step;
    const std::ptrdiff_t sy = static_cast<std::ptrdiff_t>(s.y_step);
    std::int64_t d = s.d0;
    int rx = s.nx, ry = s.ny;
    while (rx + ry > 0) {
      std::int32_t fresh = 0;
      base[idx] = static_cast<std::int16_t>(update_cell<false>(base[idx], inc4, bound4, flags, fresh));
      touched[nt] = static_cast<std::uint32_t>(idx);
      nt += log_step;
      updated -= static_cast<std::uint64_t>(static_cast<std::int64_t>(fresh));
      if (step4_is_x(d, rx, ry)) {
        idx += sx;
        d += s.add_x;
        --rx;
      } else {
        idx += sy;
        d -= s.sub_y;
        --ry;
      }
    }
    n_touched_ = nt;
    stats.cells_updated += updated;
    stats.cells_traversed += static_cast<std::uint64_t>(s.nx + s.ny);
    return false;
  }
  if (inside0 && inside1) {
    // Fast path: all cells lie in the bounding box of the two end cells, inside the map.
    DdaSteps s = make_dda_steps(u0, v0, u1, v1, c0, r0, c1, r1);
    std::ptrdiff_t idx = static_cast<std::ptrdiff_t>(index(c0, r0));
    const std::ptrdiff_t step_r = s.sy * static_cast<std::ptrdiff_t>(w);
    int nx = s.nx;
    int ny = s.ny;
    while (nx + ny > 0) {
      std::int32_t fresh = 0;
      base[idx] = static_cast<std::int16_t>(update_cell<false>(base[idx], inc4, bound4, flags, fresh));
      // Log every visit at a data-independent address: appending only fresh cells made the
      // store address depend on the cell just loaded, which serialised the loop on load latency
      // (measured 2x slower).
      touched[nt] = static_cast<std::uint32_t>(idx);
      nt += log_step;
      updated -= static_cast<std::uint64_t>(static_cast<std::int64_t>(fresh));
      const bool step_x = ny == 0 || (nx > 0 && s.t_max_x < s.t_max_y);
      if (step_x) {
        idx += s.sx;
        s.t_max_x += s.t_delta_x;
        --nx;
      } else {
        idx += step_r;
        s.t_max_y += s.t_delta_y;
        --ny;
      }
    }
    n_touched_ = nt;
    stats.cells_updated += updated;
    stats.cells_traversed += static_cast<std::uint64_t>(s.nx + s.ny);
    return false;
  }
  bool left = false;
  std::uint64_t traversed = 0;
  auto visit = [&](int c, int r) {
    if (c < 0 || r < 0 || c >= w || r >= h) {
      left = true;
      return;
    }
    const std::size_t i = index(c, r);
    std::int32_t fresh = 0;
    base[i] = static_cast<std::int16_t>(update_cell<false>(base[i], inc4, bound4, flags, fresh));
    touched[nt] = static_cast<std::uint32_t>(i);
    nt += log_step;
    updated -= static_cast<std::uint64_t>(static_cast<std::int64_t>(fresh));
    ++traversed;
  };
  if (config_.traversal == RayTraversal::kBresenham4) bresenham4_visit(u0, v0, u1, v1, visit);
  else dda_visit(u0, v0, u1, v1, visit);
  n_touched_ = nt;
  stats.cells_updated += updated;
  stats.cells_traversed += traversed;
  return left;
}

InsertStats OccupancyGrid::insert_scan(const Pose2& robot, const ScanView& scan) noexcept {
  InsertStats st;
  ++totals_.scans;
  const double lim = config_.max_abs_coordinate;
  const std::size_t nbeams = scan.ranges.size();
  if (!(std::isfinite(robot.x) && std::isfinite(robot.y) && std::isfinite(robot.theta)) ||
      std::abs(robot.x) > lim || std::abs(robot.y) > lim || nbeams > end_kind_.size() ||
      !std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment) ||
      std::isnan(scan.range_min) || std::isnan(scan.range_max)) {
    st.rejected = true;
    ++totals_.scans_rejected;
    return st;
  }
  // Sensor pose = robot pose (+) offset (SE(2) composition).
  const double ct = std::cos(robot.theta);
  const double s_t = std::sin(robot.theta);
  const double sx = robot.x + ct * config_.sensor_x - s_t * config_.sensor_y;
  const double sy = robot.y + s_t * config_.sensor_x + ct * config_.sensor_y;
  const double sth = robot.theta + config_.sensor_yaw;

  const double res = config_.resolution;
  const double u0 = (sx - config_.origin_x) / res;  // sensor position in cell units
  const double v0 = (sy - config_.origin_y) / res;
  const double fc0 = std::floor(u0);
  const double fr0 = std::floor(v0);
  // A sensor farther than max_range outside the map cannot touch it: count all beams as clipped.
  const double reach = config_.max_range / res + 2.0;
  if (fc0 < -reach || fr0 < -reach || fc0 > config_.width + reach || fr0 > config_.height + reach) {
    for (std::size_t i = 0; i < nbeams; ++i) {
      const float r = scan.ranges[i];
      if (std::isfinite(r) && r >= 0.0f && r >= scan.range_min && r >= config_.min_range)
        ++st.beams_clipped;
      else
        ++st.beams_invalid;
    }
    totals_.beams_clipped += st.beams_clipped;
    totals_.beams_invalid += st.beams_invalid;
    return st;
  }
  const int c0 = static_cast<int>(fc0);
  const int r0 = static_cast<int>(fr0);
  const bool dda = config_.traversal != RayTraversal::kBresenham;  // exact or integer 4-connected

  // Free limit of a no-return beam: the sensor saw nothing up to range_max (if it states one).
  double free_limit = std::min(config_.max_range, config_.no_return_free_range);
  if (scan.range_max > 0.0f) free_limit = std::min(free_limit, static_cast<double>(scan.range_max));
  const double min_r = std::max(config_.min_range, static_cast<double>(scan.range_min));

  // Pass 1: endpoints (hits first so that occupied wins over free within the scan, as in
  // OctoMap's computeUpdate which removes occupied keys from the free set).
  for (std::size_t i = 0; i < nbeams; ++i) {
    const float r = scan.ranges[i];
    end_kind_[i] = 0;
    if (!std::isfinite(r) || r < 0.0f || r < min_r) {
      ++st.beams_invalid;
      continue;
    }
    const double a = sth + scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const double ca = std::cos(a);
    const double sa = std::sin(a);
    const bool no_return = scan.range_max > 0.0f && r >= scan.range_max;
    const bool hit = !no_return && r <= config_.max_range;
    if (no_return && free_limit <= 0.0) {
      ++st.beams_max_range;  // ignored by configuration: no cells
      continue;
    }
    const double len = hit ? static_cast<double>(r) : (no_return ? free_limit : config_.max_range);
    const double u1 = (sx + len * ca - config_.origin_x) / res;
    const double v1 = (sy + len * sa - config_.origin_y) / res;
    const int c1 = static_cast<int>(std::floor(u1));
    const int r1 = static_cast<int>(std::floor(v1));
    if (dda) {
      end_u_[i] = u1;
      end_v_[i] = v1;
    }
    end_col_[i] = c1;
    end_row_[i] = r1;
    if (hit) {
      end_kind_[i] = 1;
      ++st.beams_hit;
      if (!mark_hit(c1, r1, st)) ++st.endpoints_outside;
    } else {
      end_kind_[i] = 2;
      ++st.beams_max_range;
    }
  }
  // Pass 2: free cells along every beam, end cell excluded.
  for (std::size_t i = 0; i < nbeams; ++i) {
    if (end_kind_[i] == 0) continue;
    const int c1 = end_col_[i];
    const int r1 = end_row_[i];
    const bool left = dda ? trace_free_dda(u0, v0, end_u_[i], end_v_[i], c0, r0, c1, r1, st)
                          : trace_free(c0, r0, c1, r1, st);
    const bool end_out = c1 < 0 || r1 < 0 || c1 >= config_.width || r1 >= config_.height;
    if (left || end_out) ++st.beams_clipped;
  }
  clear_touched();
  totals_.beams_clipped += st.beams_clipped;
  totals_.beams_invalid += st.beams_invalid;
  totals_.endpoints_outside += st.endpoints_outside;
  totals_.cells_traversed += st.cells_traversed;
  totals_.cells_updated += st.cells_updated;
  return st;
}

}  // namespace sextant::occupancy_grid
