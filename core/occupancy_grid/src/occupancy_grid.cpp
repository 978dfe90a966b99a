#include "sextant/occupancy_grid/occupancy_grid.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sextant/occupancy_grid/bresenham.hpp"
#include "sextant/occupancy_grid/free_run_update.hpp"
#include "sextant/occupancy_grid/grid_dda.hpp"
#include "sextant/worker_pool/worker_pool.hpp"

namespace sextant::occupancy_grid {
namespace {

double logit(double p) { return std::log(p / (1.0 - p)); }

// The estimated time of walking `cells` visits over `rows` rows of one beam, in units of one
// visit of the cell-by-cell walk, for balancing the threads: with rows_walk (x-major beams once
// per scan) each row costs about 1.5 visits and each cell of its run 0.2. These weights cut the
// threads' mean per-scan difference on the Intel log by about 30% against counting visits
// (measured with per-scan timing of bench_mapper_2d, two threads).
constexpr double kRowCost = 1.5;
constexpr double kRunCellCost = 0.2;
double walk_cost(bool rows_walk, int cells, int rows) {
  return rows_walk ? kRowCost * rows + kRunCellCost * cells : static_cast<double>(cells);
}

std::int16_t quantise(double log_odds) {
  return static_cast<std::int16_t>(std::lround(log_odds * static_cast<double>(kLogOddsScale)));
}

// One log-odds update (eq. 9.7 with clamping) of a packed cell w = (l << 2) | observed << 1.
// Adding inc << 2 leaves the low bits alone and the clamp bound carries the observed bit, so a
// single max (misses) or min (hits) clamps. `gate` is -1 to apply the update, 0 to keep the cell
// (already updated by this scan): with inc masked to 0, max(w | 2, bound) = w because an updated
// cell is observed and never below the bound. Branch-free: near the sensor, where beams overlap,
// a branch on the gate is unpredictable.
template <bool kHit>
inline std::int16_t updated_cell(std::int32_t w, std::int32_t inc4, std::int32_t bound4,
                                 std::int32_t gate) noexcept {
  const std::int32_t moved = (w | 2) + (inc4 & gate);
  return static_cast<std::int16_t>(kHit ? std::min(moved, bound4) : std::max(moved, bound4));
}

// Once-per-scan update of cell i: applied only if its stamp is not the current scan's; returns 1
// if applied (a distinct cell), 0 otherwise.
template <bool kHit>
inline std::uint32_t update_once(std::int16_t* cells, std::uint8_t* stamps, std::size_t i,
                                 std::int32_t inc4, std::int32_t bound4,
                                 std::uint8_t scan) noexcept {
  const std::uint32_t fresh = stamps[i] != scan ? 1u : 0u;
  cells[i] = updated_cell<kHit>(cells[i], inc4, bound4, -static_cast<std::int32_t>(fresh));
  stamps[i] = scan;
  return fresh;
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
  const std::size_t ncells =
      static_cast<std::size_t>(config.width) * static_cast<std::size_t>(config.height);
  cells_.assign(ncells, static_cast<std::int16_t>(prior_raw_ * 4));
  // One stamp byte per cell (once-per-scan mode only): the last scan (mod 255) that updated it.
  stamps_.assign(once_ ? ncells : 1u, 0u);
  beam_cos_.assign(static_cast<std::size_t>(config.max_beams), 0.0);
  beam_sin_.assign(static_cast<std::size_t>(config.max_beams), 0.0);
  const bool parallel = config.threads > 1 && config.traversal == RayTraversal::kBresenham4;
  beams_.resize(parallel ? static_cast<std::size_t>(config.threads) : 1u);
  for (BeamBuffers& b : beams_) {
    const std::size_t n = static_cast<std::size_t>(config.max_beams);
    b.col.assign(n, 0);
    b.row.assign(n, 0);
    b.kind.assign(n, 0);
    if (config.traversal != RayTraversal::kBresenham) {  // sub-cell end points
      b.u.assign(n, 0.0);
      b.v.assign(n, 0.0);
    }
    if (parallel) {
      b.cells.assign(n, -1);
      // Rows (columns) a beam inside the map spans from the sensor's: <= max_range / res + 1.
      b.row_load.assign(2 * (static_cast<std::size_t>(config.max_range / config.resolution) + 4),
                        0.0);
      b.col_load.assign(b.row_load.size(), 0.0);
    }
  }
  if (parallel) {
    shares_.resize(static_cast<std::size_t>(config.threads));
    speed_.assign(static_cast<std::size_t>(config.threads),
                  3.0e8);  // walk_cost / s, equal to start
    pool_ = std::make_unique<WorkerPool>(config.threads);
  }
}

OccupancyGrid::~OccupancyGrid() = default;
OccupancyGrid::OccupancyGrid(OccupancyGrid&&) noexcept = default;
OccupancyGrid& OccupancyGrid::operator=(OccupancyGrid&&) noexcept = default;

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
  std::fill(stamps_.begin(), stamps_.end(), std::uint8_t{0});
  scan_stamp_ = 0;
  stamped_ = StampBox{};
}

// Stamp of the next scan, 1..255 (0 = "no scan"). On wrap-around every stamp is reset, so a
// stale stamp can never equal the current one: one pass every 255 scans over the rectangle of
// cells the scans since the last reset could have stamped (stamped_), instead of a log of the
// visited cells or a pass over the whole map (4 MB with the defaults; the Intel log stamps a
// sixth of it).
void OccupancyGrid::next_scan_stamp() noexcept {
  if (scan_stamp_ == 255) {
    const std::size_t w = static_cast<std::size_t>(config_.width);
    for (int r = stamped_.rmin; r <= stamped_.rmax; ++r) {
      std::uint8_t* const row = stamps_.data() + static_cast<std::size_t>(r) * w;
      std::fill(row + stamped_.cmin, row + stamped_.cmax + 1, std::uint8_t{0});
    }
    stamped_ = StampBox{};
    scan_stamp_ = 0;
  }
  ++scan_stamp_;
}

// Every cell a scan stamps lies on a segment from the sensor's cell to an end cell (4-connected
// walks and the DDA stay within their end cells' bounding box), inside the map.
void OccupancyGrid::note_stamped(const BeamBuffers& b) noexcept {
  if (b.box_cmin > b.box_cmax) return;  // no beam traced
  const int cmin = std::max(0, std::min(job_.c0, b.box_cmin));
  const int cmax = std::min(config_.width - 1, std::max(job_.c0, b.box_cmax));
  const int rmin = std::max(0, std::min(job_.r0, b.box_rmin));
  const int rmax = std::min(config_.height - 1, std::max(job_.r0, b.box_rmax));
  if (cmin > cmax || rmin > rmax) return;  // all outside the map
  stamped_.cmin = std::min(stamped_.cmin, cmin);
  stamped_.cmax = std::max(stamped_.cmax, cmax);
  stamped_.rmin = std::min(stamped_.rmin, rmin);
  stamped_.rmax = std::max(stamped_.rmax, rmax);
}

void OccupancyGrid::update_beam_table(const ScanView& scan, std::size_t nbeams) noexcept {
  // Bit patterns, so that a NaN key never matches and -0.0 is not +0.0.
  if (nbeams <= table_beams_ && std::bit_cast<std::uint32_t>(scan.angle_min) == table_angle_min_ &&
      std::bit_cast<std::uint32_t>(scan.angle_increment) == table_angle_increment_)
    return;
  for (std::size_t i = 0; i < nbeams; ++i) {
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    beam_cos_[i] = std::cos(a);
    beam_sin_[i] = std::sin(a);
  }
  table_beams_ = nbeams;
  table_angle_min_ = std::bit_cast<std::uint32_t>(scan.angle_min);
  table_angle_increment_ = std::bit_cast<std::uint32_t>(scan.angle_increment);
}

bool OccupancyGrid::mark_hit(int col, int row, InsertStats& stats) noexcept {
  if (col < 0 || row < 0 || col >= config_.width || row >= config_.height) return false;
  const std::size_t i = index(col, row);
  const std::int32_t inc4 = hit_inc_ * 4;
  const std::int32_t bound4 = lo_max_ * 4 + kObservedBit;
  if (once_) {
    stats.cells_updated +=
        update_once<true>(cells_.data(), stamps_.data(), i, inc4, bound4, scan_stamp_);
  } else {
    cells_[i] = updated_cell<true>(cells_[i], inc4, bound4, -1);
    ++stats.cells_updated;
  }
  ++stats.cells_traversed;
  return true;
}

// The free-cell walks. Each fast path is one loop over a precomputed cell count with both index
// steps precomputed (the map is convex: a segment between two inside cells stays inside, so the
// ray is clipped to the map once, before tracing, instead of per cell); kOnce selects the
// stamped once-per-scan update at compile time so that the loop keeps everything in registers.
template <bool kOnce>
std::uint64_t OccupancyGrid::walk8(std::size_t start, int c0, int r0, int c1, int r1) noexcept {
  const LineSteps s = make_line_steps(c0, r0, c1, r1, config_.width);
  std::int16_t* const base = cells_.data();
  std::uint8_t* const stamps = stamps_.data();
  const std::uint8_t scan = scan_stamp_;
  const std::int32_t inc4 = miss_inc_ * 4;
  const std::int32_t bound4 = lo_min_ * 4 + kObservedBit;
  std::ptrdiff_t idx = static_cast<std::ptrdiff_t>(start);
  const std::ptrdiff_t straight = s.major_step;
  const std::ptrdiff_t minor = s.minor_step;
  const std::int32_t e_straight = static_cast<std::int32_t>(s.d_minor2);
  const std::int32_t e_minor = static_cast<std::int32_t>(-s.d_major2);
  std::int32_t err = static_cast<std::int32_t>(s.err0);
  std::uint64_t fresh = 0;
  for (int k = 0; k < s.n; ++k) {
    const std::size_t i = static_cast<std::size_t>(idx);
    if constexpr (kOnce)
      fresh += update_once<false>(base, stamps, i, inc4, bound4, scan);
    else
      base[i] = updated_cell<false>(base[i], inc4, bound4, -1);
    // Minor step when err >= 0 (bresenham.hpp): mask = ~(err >> 31) is -1 then, 0 otherwise.
    const std::int32_t step_mask = ~(err >> 31);
    idx += straight + (minor & static_cast<std::ptrdiff_t>(step_mask));
    err += e_straight + (e_minor & step_mask);
  }
  return kOnce ? fresh : static_cast<std::uint64_t>(s.n);
}

template <bool kOnce>
std::uint64_t OccupancyGrid::walk4(std::size_t start, std::int64_t d, int n,
                                   const LineSteps4& s) noexcept {
  std::int16_t* __restrict const base = cells_.data();
  const std::int32_t inc4 = miss_inc_ * 4;
  const std::int32_t bound4 = lo_min_ * 4 + kObservedBit;
  std::ptrdiff_t idx = static_cast<std::ptrdiff_t>(start);
  const std::ptrdiff_t sy = static_cast<std::ptrdiff_t>(s.y_step);
  if constexpr (kOnce) {
    // Two pointers stepped by one delta (with two bases and an index GCC spilled the stamps'
    // base), stores only for a fresh cell, and the x / y choice (see bresenham4_visit) as a
    // branch: 221 M walk instructions per Intel log instead of 309 M with the branch-free masked
    // update and step, and less time (cachegrind on bench_mapper_2d).
    std::int16_t* __restrict cell = base + idx;
    std::uint8_t* __restrict stamp = stamps_.data() + idx;
    const std::uint8_t scan = scan_stamp_;
    std::uint64_t fresh = 0;
    const std::ptrdiff_t sx = s.x_step;
    const std::int64_t add_x = s.add_x;
    const std::int64_t minus_sub_y = -s.sub_y;
    for (int k = n; k > 0; --k) {
      if (*stamp != scan) {
        *stamp = scan;
        *cell = static_cast<std::int16_t>(std::max((*cell | kObservedBit) + inc4, bound4));
        ++fresh;
      }
      const bool x = d < 0;
      const std::ptrdiff_t delta = x ? sx : sy;
      d += x ? add_x : minus_sub_y;
      cell += delta;
      stamp += delta;
    }
    return fresh;
  } else {
    // A branch-free step: m = -1 steps x, 0 steps y.
    const std::ptrdiff_t dxy = s.x_step - sy;
    const std::int64_t dd = s.add_x + s.sub_y;
    const std::int64_t sub_y = s.sub_y;
    for (int k = n; k > 0; --k) {
      base[idx] = updated_cell<false>(base[idx], inc4, bound4, -1);
      const std::int64_t m = d >> 63;
      idx += sy + (dxy & static_cast<std::ptrdiff_t>(m));
      d += (dd & m) - sub_y;
    }
    return static_cast<std::uint64_t>(n);
  }
}

std::uint64_t OccupancyGrid::walk4_once(std::size_t start, const LineSteps4& s) noexcept {
  const std::int64_t n = s.nx + s.ny;
  if (n == 0) return 0;
  const std::ptrdiff_t p = static_cast<std::ptrdiff_t>(start);
  const std::ptrdiff_t all = static_cast<std::ptrdiff_t>(cells_.size());
  if (s.ny == 0) return walk4_rows(p, n - 1, 0, n, s, Line4Rows{}, 0, all);        // one row
  if (s.add_x > s.sub_y) return walk4<true>(start, s.d0, static_cast<int>(n), s);  // steep
  const Line4Rows rows = make_line4_rows(s);
  std::int64_t k = 0, t = 0;
  if (!line4_row_entry(s, rows, Line4State{0, 0, s.d0}, k, t))  // start on a border
    return walk4<true>(start, s.d0, static_cast<int>(n), s);
  return walk4_rows(p, k, t, n, s, rows, 0, all);
}

std::uint64_t OccupancyGrid::walk4_rows(std::ptrdiff_t p, std::int64_t k, std::int64_t t,
                                        std::int64_t count, const LineSteps4& s,
                                        const Line4Rows& rows, std::ptrdiff_t lo,
                                        std::ptrdiff_t hi) noexcept {
  const MissUpdate u{miss_inc_ * 4, lo_min_ * 4 + kObservedBit, scan_stamp_};
  const std::ptrdiff_t ys = static_cast<std::ptrdiff_t>(s.y_step);
  return s.x_step > 0
             ? free_rows<true>(cells_.data(), stamps_.data(), p, k, t, count, ys, rows, lo, hi, u)
             : free_rows<false>(cells_.data(), stamps_.data(), p, k, t, count, ys, rows, lo, hi, u);
}

template <bool kOnce>
std::uint64_t OccupancyGrid::walk_dda(std::size_t start, double u0, double v0, double u1, double v1,
                                      int c0, int r0, int c1, int r1) noexcept {
  DdaSteps s = make_dda_steps(u0, v0, u1, v1, c0, r0, c1, r1);
  std::int16_t* const base = cells_.data();
  std::uint8_t* const stamps = stamps_.data();
  const std::uint8_t scan = scan_stamp_;
  const std::int32_t inc4 = miss_inc_ * 4;
  const std::int32_t bound4 = lo_min_ * 4 + kObservedBit;
  std::ptrdiff_t idx = static_cast<std::ptrdiff_t>(start);
  const std::ptrdiff_t step_r = s.sy * static_cast<std::ptrdiff_t>(config_.width);
  int nx = s.nx;
  int ny = s.ny;
  std::uint64_t fresh = 0;
  while (nx + ny > 0) {
    const std::size_t i = static_cast<std::size_t>(idx);
    if constexpr (kOnce)
      fresh += update_once<false>(base, stamps, i, inc4, bound4, scan);
    else
      base[i] = updated_cell<false>(base[i], inc4, bound4, -1);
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
  return kOnce ? fresh : static_cast<std::uint64_t>(s.nx + s.ny);
}

bool OccupancyGrid::trace_free(double u0, double v0, double u1, double v1, int c0, int r0, int c1,
                               int r1, InsertStats& stats) noexcept {
  const int w = config_.width;
  const int h = config_.height;
  const bool inside0 = c0 >= 0 && r0 >= 0 && c0 < w && r0 < h;
  const bool inside1 = c1 >= 0 && r1 >= 0 && c1 < w && r1 < h;
  if (inside0 && inside1) {
    const std::size_t start = index(c0, r0);
    std::uint64_t n = 0, fresh = 0;
    switch (config_.traversal) {
      case RayTraversal::kBresenham:
        n = static_cast<std::uint64_t>(std::max(std::abs(c1 - c0), std::abs(r1 - r0)));
        fresh = once_ ? walk8<true>(start, c0, r0, c1, r1) : walk8<false>(start, c0, r0, c1, r1);
        break;
      case RayTraversal::kBresenham4: {
        const LineSteps4 s = make_line_steps4(u0, v0, u1, v1, c0, r0, c1, r1, w);
        n = static_cast<std::uint64_t>(s.nx + s.ny);
        fresh = once_ ? walk4_once(start, s) : walk4<false>(start, s.d0, s.nx + s.ny, s);
        break;
      }
      case RayTraversal::kExactDda:
        n = static_cast<std::uint64_t>(std::abs(c1 - c0) + std::abs(r1 - r0));
        fresh = once_ ? walk_dda<true>(start, u0, v0, u1, v1, c0, r0, c1, r1)
                      : walk_dda<false>(start, u0, v0, u1, v1, c0, r0, c1, r1);
        break;
    }
    stats.cells_traversed += n;
    stats.cells_updated += fresh;
    return false;
  }
  // Slow path: part of the segment is outside; visit with bounds checks.
  bool left = false;
  std::uint64_t traversed = 0, fresh = 0;
  std::int16_t* const base = cells_.data();
  const std::int32_t inc4 = miss_inc_ * 4;
  const std::int32_t bound4 = lo_min_ * 4 + kObservedBit;
  auto visit = [&](int c, int r) {
    if (c < 0 || r < 0 || c >= w || r >= h) {
      left = true;
      return;
    }
    const std::size_t i = index(c, r);
    if (once_) {
      fresh += update_once<false>(base, stamps_.data(), i, inc4, bound4, scan_stamp_);
    } else {
      base[i] = updated_cell<false>(base[i], inc4, bound4, -1);
      ++fresh;
    }
    ++traversed;
  };
  switch (config_.traversal) {
    case RayTraversal::kBresenham:
      bresenham_visit(c0, r0, c1, r1, visit);
      break;
    case RayTraversal::kBresenham4:
      bresenham4_visit(u0, v0, u1, v1, visit);
      break;
    case RayTraversal::kExactDda:
      dda_visit(u0, v0, u1, v1, visit);
      break;
  }
  stats.cells_updated += fresh;
  stats.cells_traversed += traversed;
  return left;
}

void OccupancyGrid::scan_job(void* grid, int worker, int /*workers*/) {
  static_cast<OccupancyGrid*>(grid)->scan_worker(worker);
}

// Pass 1: each beam's end cell and kind, and the beam counts. Pure: cells are marked later.
void OccupancyGrid::compute_beams(BeamBuffers& b, InsertStats& st) const noexcept {
  const ScanJob& job = job_;
  const ScanView& scan = *job.scan;
  const double inv_res = 1.0 / config_.resolution;
  const bool dda = config_.traversal != RayTraversal::kBresenham;  // exact or integer 4-connected
  b.box_cmin = b.box_rmin = std::numeric_limits<int>::max();
  b.box_cmax = b.box_rmax = std::numeric_limits<int>::min();
  for (std::size_t i = 0; i < job.nbeams; ++i) {
    const float r = scan.ranges[i];
    b.kind[i] = 0;
    if (!std::isfinite(r) || r < 0.0f || r < job.min_r) {
      ++st.beams_invalid;
      continue;
    }
    // Direction of beam i: the sensor's heading composed with the beam's angle in the sensor
    // frame (the latter from the per-geometry table: one sincos per beam per scan is ~15% of
    // the whole insertion otherwise).
    const double ca = job.cos_s * beam_cos_[i] - job.sin_s * beam_sin_[i];
    const double sa = job.sin_s * beam_cos_[i] + job.cos_s * beam_sin_[i];
    const bool no_return = scan.range_max > 0.0f && r >= scan.range_max;
    const bool hit = !no_return && r <= config_.max_range;
    if (no_return && job.free_limit <= 0.0) {
      ++st.beams_max_range;  // ignored by configuration: no cells
      continue;
    }
    const double len =
        hit ? static_cast<double>(r) : (no_return ? job.free_limit : config_.max_range);
    const double u1 = (job.sx + len * ca - config_.origin_x) * inv_res;
    const double v1 = (job.sy + len * sa - config_.origin_y) * inv_res;
    const int c1 = static_cast<int>(floor_to_int64(u1));
    const int r1 = static_cast<int>(floor_to_int64(v1));
    if (dda) {
      b.u[i] = u1;
      b.v[i] = v1;
    }
    b.col[i] = c1;
    b.row[i] = r1;
    b.box_cmin = std::min(b.box_cmin, c1);
    b.box_cmax = std::max(b.box_cmax, c1);
    b.box_rmin = std::min(b.box_rmin, r1);
    b.box_rmax = std::max(b.box_rmax, r1);
    if (hit) {
      b.kind[i] = 1;
      ++st.beams_hit;
      if (c1 < 0 || r1 < 0 || c1 >= config_.width || r1 >= config_.height) ++st.endpoints_outside;
    } else {
      b.kind[i] = 2;
      ++st.beams_max_range;
    }
  }
}

// The work of one worker: its own copy of pass 1 (recomputing the end points costs less than
// reading them from another core's cache), the cuts (every worker computes the same ones from
// the same numbers), then the hits and the walks inside its range.
void OccupancyGrid::scan_worker(int worker) noexcept {
  BeamBuffers& b = beams_[static_cast<std::size_t>(worker)];
  WorkerShare& share = shares_[static_cast<std::size_t>(worker)];
  share.stats = InsertStats{};
  share.work = 0.0;
  share.seconds = 0.0;
  compute_beams(b, share.stats);
  plan_cuts(b);
  const auto t_start = std::chrono::steady_clock::now();
  const Cut lo = b.cut[worker];
  const Cut hi = b.cut[worker + 1];
  const ScanJob& job = job_;
  const int w = config_.width;
  const int r0 = job.r0;
  const std::size_t start = index(job.c0, r0);
  const std::int64_t U0 = to_subcell(job.u0), V0 = to_subcell(job.v0);  // as make_line_steps4
  // Rows with cells in the range: [lo.row, last_row].
  const int last_row = hi.col > 0 ? hi.row : hi.row - 1;
  const bool one_row = lo.row == hi.row;
  // The hits in the range first (occupied wins within the scan).
  InsertStats& st = share.stats;
  for (std::size_t i = 0; i < job.nbeams; ++i) {
    if (b.kind[i] != 1 || b.cells[i] < 0) continue;
    const int r1 = b.row[i];
    const int c1 = b.col[i];
    const bool after_lo = r1 > lo.row || (r1 == lo.row && c1 >= lo.col);
    const bool before_hi = r1 < hi.row || (r1 == hi.row && c1 < hi.col);
    if (after_lo && before_hi) (void)mark_hit(c1, r1, st);
  }
  std::uint64_t updated = 0;
  double work = 0.0;  // walk_cost of the runs walked
  const std::ptrdiff_t lo_idx = static_cast<std::ptrdiff_t>(index(lo.col, lo.row));
  const std::ptrdiff_t hi_idx = static_cast<std::ptrdiff_t>(index(hi.col, hi.row));
  for (std::size_t i = 0; i < job.nbeams; ++i) {
    const std::int32_t n = b.cells[i];
    if (n <= 0) continue;  // serial (-1) or empty
    const int r1 = b.row[i];
    if (std::max(r0, r1) < lo.row || std::min(r0, r1) > last_row) continue;
    const LineSteps4 s = make_line_steps4_fixed(U0, V0, to_subcell(b.u[i]), to_subcell(b.v[i]),
                                                job.c0, r0, b.col[i], r1, w);
    const bool up = s.y_step > 0;
    // Linear index of visit at.visit + t0, t0 x steps into the row run that starts at `at`.
    const auto cell_of = [&](const Line4State& at, int t0) {
      const int y_steps = at.visit - at.x_steps;
      return static_cast<std::ptrdiff_t>(start) + (at.x_steps + t0) * s.x_step +
             y_steps * static_cast<std::ptrdiff_t>(s.y_step);
    };
    // Whole rows [ra, rb): one run of visits.
    const auto rows = [&](int ra, int rb) {
      if (ra >= rb) return;
      const Line4State in = line4_state_entering_row(s, up ? ra - r0 : r0 - rb + 1);
      const Line4State out_state = line4_state_entering_row(s, up ? rb - r0 : r0 - ra + 1);
      const int out = out_state.visit;
      if (out <= in.visit) return;
      const int count = out - in.visit;
      const std::ptrdiff_t p = cell_of(in, 0);
      const int n_rows = std::max(1, (out - out_state.x_steps) - (in.visit - in.x_steps));
      work += walk_cost(once_ && s.add_x <= s.sub_y, count, n_rows);
      if (!once_ || s.add_x > s.sub_y) {
        updated += once_ ? walk4<true>(static_cast<std::size_t>(p), in.d, count, s)
                         : walk4<false>(static_cast<std::size_t>(p), in.d, count, s);
      } else if (s.ny == 0) {  // one row (add_x may be 0: no recurrence)
        updated += walk4_rows(p, count - 1, 0, count, s, Line4Rows{}, lo_idx, hi_idx);
      } else {
        const Line4Rows rs = make_line4_rows(s);
        std::int64_t k = 0, t = 0;
        if (!line4_row_entry(s, rs, in, k, t)) {  // the first row after a start on a border
          updated += walk4<true>(static_cast<std::size_t>(p), in.d, count, s);
          return;
        }
        updated += walk4_rows(p, k, t, count, s, rs, lo_idx, hi_idx);
      }
    };
    // Columns [ca, cb) of row `row`: part of the beam's x run in that row.
    const auto part = [&](int row, int ca, int cb) {
      const int m = up ? row - r0 : r0 - row;
      if (m < 0 || m > s.ny) return;
      const Line4State in = line4_state_entering_row(s, m);
      const int len = line4_state_entering_row(s, m + 1).visit - in.visit;
      // Visit in.visit + t is in column c0 + x_step (in.x_steps + t).
      const int base = s.x_step > 0 ? job.c0 + in.x_steps : job.c0 - in.x_steps;
      const int t0 = std::max(0, s.x_step > 0 ? ca - base : base - cb + 1);
      const int t1 = std::min(len, s.x_step > 0 ? cb - base : base - ca + 1);
      if (t1 <= t0) return;
      const int count = t1 - t0;
      const std::ptrdiff_t p = cell_of(in, t0);
      work += walk_cost(once_, count, 1);
      if (once_)  // within one row: count - 1 x steps
        updated += walk4_rows(p, count - 1, 0, count, s, Line4Rows{}, lo_idx, hi_idx);
      else
        updated += walk4<false>(static_cast<std::size_t>(p), in.d + t0 * s.add_x, count, s);
    };
    if (lo.col > 0) part(lo.row, lo.col, one_row ? hi.col : w);
    rows(lo.col > 0 ? lo.row + 1 : lo.row, hi.row);
    if (hi.col > 0 && !(one_row && lo.col > 0)) part(hi.row, 0, hi.col);
  }
  st.cells_updated += updated;
  share.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  share.work = work;
}

// Which beams the workers trace (segment inside the map: cells[i] = |dx| + |dy| visits; -1
// otherwise, traced on the calling thread afterwards), and the cuts: the estimated walk time per
// row (walk_cost), each beam's spread evenly over its rows, cut where the running sum passes
// job_.split[k] of all.
void OccupancyGrid::plan_cuts(BeamBuffers& b) const noexcept {
  const ScanJob& job = job_;
  const int w = config_.width;
  const int h = config_.height;
  const int c0 = job.c0, r0 = job.r0;
  const int reach = static_cast<int>(b.row_load.size() / 2) - 1;
  // Zero between scans: only the entries a scan used are cleared after it.
  double* const load = b.row_load.data() + reach;  // load[k]: row r0 + k (difference array)
  std::uint64_t total = 0;
  double sampled = 0.0;  // walk_cost of the beams that set the loads
  int rmin = r0, rmax = r0;
  // The loads from every stride-th beam (about 48 per scan): neighbouring beams are alike, and the
  // balance only needs to be close (a worker that ends early costs the difference, nothing more),
  // while the loads and the cut row were a sixth of each worker's time with every beam.
  b.stride = std::max<std::size_t>(1, job.nbeams / 48);
  std::size_t next_sample = 0;
  for (std::size_t i = 0; i < job.nbeams; ++i) {
    const bool sample = i == next_sample;  // i % stride == 0, as cut_in_row's beams
    if (sample) next_sample += b.stride;
    b.cells[i] = -1;
    if (b.kind[i] == 0) continue;
    const int c1 = b.col[i];
    const int r1 = b.row[i];
    if (c1 < 0 || r1 < 0 || c1 >= w || r1 >= h) continue;
    const std::int32_t n = std::abs(c1 - c0) + std::abs(r1 - r0);
    b.cells[i] = n;
    total += static_cast<std::uint64_t>(n);
    // The workers' ranges span the rows of every beam; the clamp only guards the load arrays
    // (|r1 - r0| <= max_range / res + 1 < reach for a valid config).
    const int a = std::max(std::min(r0, r1), r0 - reach + 1);
    const int e = std::min(std::max(r0, r1), r0 + reach - 1);
    rmin = std::min(rmin, a);
    rmax = std::max(rmax, e);
    if (!sample || n == 0) continue;
    const int dy = std::abs(r1 - r0);
    const double cost = walk_cost(once_ && std::abs(c1 - c0) >= dy, n, dy + 1);
    sampled += cost;
    const double per_row = cost / static_cast<double>(e - a + 1);
    load[a - r0] += per_row;
    load[e + 1 - r0] -= per_row;
  }
  b.visits = total;
  // The ranges cover rows rmin..rmax (the sensor's row included, where beams that end in the
  // sensor's cell have their hit); with no sampled visits worker 0 takes them all.
  const int workers = pool_->size();
  b.cut[0] = {rmin, 0};
  b.cut[workers] = {rmax + 1, 0};
  int k = sampled > 0.0 ? 1 : workers;
  double rate = 0.0, below = 0.0;  // cost per row; cost of the rows before r
  for (int r = rmin; r <= rmax && k < workers; ++r) {
    rate += load[r - r0];
    while (k < workers && below + rate >= sampled * job_.split[k]) {
      b.cut[k] = cut_in_row(b, r, sampled * job_.split[k] - below);
      const Cut& prev = b.cut[k - 1];
      if (b.cut[k].row < prev.row || (b.cut[k].row == prev.row && b.cut[k].col < prev.col))
        b.cut[k] = prev;
      ++k;
    }
    below += rate;
  }
  for (; k < workers; ++k) b.cut[k] = b.cut[workers];
  std::fill(load + (rmin - r0), load + (rmax + 2 - r0), 0.0);
}

// Where in row `row` the cut falls that leaves `want` of the row's cost before it: each beam's
// share of the row (as in the row loads) spread evenly over the columns its segment crosses in
// that row (difference array, columns c0 + k).
OccupancyGrid::Cut OccupancyGrid::cut_in_row(BeamBuffers& b, int row, double want) const noexcept {
  const ScanJob& job = job_;
  const int c0 = job.c0, r0 = job.r0;
  const double u0 = job.u0, v0 = job.v0;
  const int reach = static_cast<int>(b.col_load.size() / 2) - 1;
  double* const load = b.col_load.data() + reach;  // zero outside calls, as row_load
  int cmin = c0, cmax = c0;
  for (std::size_t i = 0; i < job.nbeams; i += b.stride) {  // the beams of the row loads
    const std::int32_t n = b.cells[i];
    if (n <= 0) continue;
    const int r1 = b.row[i];
    if (row < std::min(r0, r1) || row > std::max(r0, r1)) continue;
    const double u1 = b.u[i], v1 = b.v[i];
    // The segment's x extent within v in [row, row + 1) (the whole segment if horizontal).
    double xa = u0, xb = u1;
    if (r1 != r0) {
      const double slope = (u1 - u0) / (v1 - v0);
      const double va = std::clamp(static_cast<double>(row), std::min(v0, v1), std::max(v0, v1));
      const double vb =
          std::clamp(static_cast<double>(row + 1), std::min(v0, v1), std::max(v0, v1));
      xa = u0 + (va - v0) * slope;
      xb = u0 + (vb - v0) * slope;
    }
    const int c1 = b.col[i] - c0;
    const int lo = std::max(std::min(0, c1), -reach + 1), hi = std::min(std::max(0, c1), reach - 1);
    const int ca = std::clamp(static_cast<int>(floor_to_int64(std::min(xa, xb))) - c0, lo, hi);
    const int cb = std::clamp(static_cast<int>(floor_to_int64(std::max(xa, xb))) - c0, lo, hi);
    const int dy = std::abs(r1 - r0);
    const double per_col = walk_cost(once_ && std::abs(c1) >= dy, n, dy + 1) /
                           static_cast<double>(dy + 1) / static_cast<double>(cb - ca + 1);
    load[ca] += per_col;
    load[cb + 1] -= per_col;
    cmin = std::min(cmin, c0 + ca);
    cmax = std::max(cmax, c0 + cb);
  }
  double rate = 0.0, below = 0.0;
  Cut cut{row + 1, 0};
  for (int c = cmin; c <= cmax; ++c) {
    rate += load[c - c0];
    below += rate;
    if (below >= want) {
      if (c + 1 < config_.width) cut = Cut{row, c + 1};
      break;
    }
  }
  std::fill(load + (cmin - c0), load + (cmax + 2 - c0), 0.0);
  return cut;
}

InsertStats OccupancyGrid::insert_scan(const Pose2& robot, const ScanView& scan) noexcept {
  InsertStats st;
  ++totals_.scans;
  const double lim = config_.max_abs_coordinate;
  const std::size_t nbeams = scan.ranges.size();
  if (!(std::isfinite(robot.x) && std::isfinite(robot.y) && std::isfinite(robot.theta)) ||
      std::abs(robot.x) > lim || std::abs(robot.y) > lim || nbeams > beams_[0].kind.size() ||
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

  // Free limit of a no-return beam: the sensor saw nothing up to range_max (if it states one).
  double free_limit = std::min(config_.max_range, config_.no_return_free_range);
  if (scan.range_max > 0.0f) free_limit = std::min(free_limit, static_cast<double>(scan.range_max));

  update_beam_table(scan, nbeams);
  if (once_) next_scan_stamp();
  job_.scan = &scan;
  job_.nbeams = nbeams;
  job_.sx = sx;
  job_.sy = sy;
  job_.cos_s = std::cos(sth);
  job_.sin_s = std::sin(sth);
  job_.u0 = u0;
  job_.v0 = v0;
  job_.c0 = c0;
  job_.r0 = r0;
  job_.free_limit = free_limit;
  job_.min_r = std::max(config_.min_range, static_cast<double>(scan.range_min));
  BeamBuffers& b = beams_[0];
  const bool inside0 = c0 >= 0 && r0 >= 0 && c0 < config_.width && r0 < config_.height;
  if (pool_ && inside0) {
    // Workers: pass 1 each, hits and walks inside the map by range; here the beams that leave
    // it (their end points are outside: nothing to mark).
    const int workers = pool_->size();
    double speed_sum = 0.0;
    for (int k = 0; k < workers; ++k) speed_sum += speed_[static_cast<std::size_t>(k)];
    job_.split[0] = 0.0;
    for (int k = 0; k < workers; ++k)
      job_.split[k + 1] = job_.split[k] + speed_[static_cast<std::size_t>(k)] / speed_sum;
    job_.split[workers] = 1.0;
    pool_->run(&OccupancyGrid::scan_job, this);
    // Each worker's walk_cost per second, smoothed over scans: a core that runs slower (another
    // process on it, a busy hypervisor) gets a smaller share of the next scans.
    for (int k = 0; k < workers; ++k) {
      const WorkerShare& sh = shares_[static_cast<std::size_t>(k)];
      if (sh.work < 1000.0 || !(sh.seconds > 0.0)) continue;
      double& v = speed_[static_cast<std::size_t>(k)];
      v = 0.9 * v + 0.1 * (sh.work / sh.seconds);
    }
    const InsertStats& first = shares_[0].stats;
    st.beams_hit = first.beams_hit;
    st.beams_max_range = first.beams_max_range;
    st.beams_invalid = first.beams_invalid;
    st.endpoints_outside = first.endpoints_outside;
    st.cells_traversed = b.visits;
    for (const WorkerShare& sh : shares_) {
      st.cells_traversed += sh.stats.cells_traversed;  // end cells marked
      st.cells_updated += sh.stats.cells_updated;
    }
    for (std::size_t i = 0; i < nbeams; ++i) {
      if (b.kind[i] == 0 || b.cells[i] >= 0) continue;
      (void)trace_free(u0, v0, b.u[i], b.v[i], c0, r0, b.col[i], b.row[i], st);
      ++st.beams_clipped;  // its end cell is outside the map
    }
  } else {
    // Pass 1, then the hits (occupied wins over free within the scan, as in OctoMap's
    // computeUpdate which removes occupied keys from the free set), then the free cells along
    // every beam, end cell excluded.
    compute_beams(b, st);
    for (std::size_t i = 0; i < nbeams; ++i)
      if (b.kind[i] == 1) (void)mark_hit(b.col[i], b.row[i], st);
    const bool dda = config_.traversal != RayTraversal::kBresenham;
    for (std::size_t i = 0; i < nbeams; ++i) {
      if (b.kind[i] == 0) continue;
      const int c1 = b.col[i];
      const int r1 = b.row[i];
      const bool left = dda ? trace_free(u0, v0, b.u[i], b.v[i], c0, r0, c1, r1, st)
                            : trace_free(u0, v0, 0.0, 0.0, c0, r0, c1, r1, st);
      const bool end_out = c1 < 0 || r1 < 0 || c1 >= config_.width || r1 >= config_.height;
      if (left || end_out) ++st.beams_clipped;
    }
  }
  if (once_) note_stamped(b);  // beams_[0]: computed by worker 0, this thread
  totals_.beams_clipped += st.beams_clipped;
  totals_.beams_invalid += st.beams_invalid;
  totals_.endpoints_outside += st.endpoints_outside;
  totals_.cells_traversed += st.cells_traversed;
  totals_.cells_updated += st.cells_updated;
  return st;
}

}  // namespace sextant::occupancy_grid
