#pragma once
// Fixed-capacity 2D log-odds occupancy grid fed by planar range scans with known poses.
//
// World <-> cell convention (same as ROS map_server / sextant::occupancy_grid_t):
//   cell (col, row) covers [origin_x + col*res, origin_x + (col+1)*res) x
//                          [origin_y + row*res, origin_y + (row+1)*res);
//   col = floor((x - origin_x) / res), row = floor((y - origin_y) / res)  (round towards -inf);
//   the centre of cell (col, row) is origin + (index + 0.5) * res. Row 0 is the lowest y.
// Storage: row-major, index = row * width + col (8 x 8 tiles were measured slower here: the
// per-cell tiled index costs more than the cache lines it saves, see tests/bench/mapper).
// One int16 per cell (2 bytes, so the explored part of a building at 5 cm stays in L2): bits
// 15..2 the clamped log-odds in units of 1/kLogOddsScale (|l| <= 8.19), bit 1 "observed", bit 0
// unused (0). In once-per-scan mode a parallel byte per cell holds the stamp (1..255) of the last
// scan that updated it, so "already updated by this scan" costs no log and no clearing pass.
// There the default traversal walks x-major beams row by row, each row's cells as one run
// updated eight at a time with SSE2 (free_run_update.hpp; no branch per visit), and steep beams
// cell by cell (a row run per cell, or a column-run loop, measured no faster there).
//
// Beams are traced with config.traversal (default: 4-connected integer Bresenham from the
// sensor's sub-cell position; or 8-connected Bresenham from the sensor cell, or the exact
// 4-connected floating-point traversal OctoMap uses); cells along the beam are free, the end
// cell occupied. Sensor and end points stay within 2^22 cells of the origin (width <= 2^20,
// max_range / resolution <= 10^6), the bound of bresenham.hpp's fixed-point arithmetic.
//
// Update rule (Thrun, Burgard, Fox, Probabilistic Robotics, Table 9.1, eq. 9.7):
//   l_t = clamp(l_{t-1} + logit(p_meas) - logit(prior), logit(clamp_min), logit(clamp_max)).
// With config.update_once_per_scan (default), as in OctoMap's insertPointCloud, every cell is
// updated at most once per scan and a cell that is an endpoint of any beam of the scan gets the
// hit update only (occupied wins over free). Without it every visit updates (classic grid
// mapping, faster; cells near the sensor then get several misses per scan).
//
// Ownership: the grid owns its cells; scans are read-only views valid for the call.
// Threading: not thread-safe; one writer. With config.threads > 1 the grid owns threads - 1
// helper threads (started at construction) that insert_scan() uses and waits for.
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "sextant/occupancy_grid/grid_config.hpp"

namespace sextant {
class WorkerPool;
}

namespace sextant::occupancy_grid {

struct LineSteps4;  // bresenham.hpp
struct Line4Rows;   // bresenham.hpp

inline constexpr float kLogOddsScale = 1000.0f;  // log-odds unit = 1e-3 (14-bit: |l| <= 8.19)

enum class CellState : std::uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

// A planar pose [m, m, rad] of the robot (base) in the map frame.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

// One planar scan in the sensor frame: beam i at angle angle_min + i * angle_increment [rad]
// counter-clockwise from the sensor's +x. Semantics of laser_scan_t: a non-finite, negative or
// below-range_min reading is invalid; a reading >= range_max is a max-range reading (no return).
struct ScanView {
  std::span<const float> ranges;  // [m]
  float angle_min = 0.0f;         // [rad]
  float angle_increment = 0.0f;   // [rad]
  float range_min = 0.0f;         // [m]
  float range_max = 0.0f;         // [m]; <= 0 means "no sensor limit"
};

// What one insert_scan() did.
struct InsertStats {
  bool rejected = false;                // whole scan skipped (bad pose, too many beams, bad angles)
  std::uint32_t beams_hit = 0;          // beams with an endpoint marked occupied
  std::uint32_t beams_max_range = 0;    // beams traced free up to max_range with no endpoint
  std::uint32_t beams_invalid = 0;      // NaN / Inf / negative / below-min readings skipped
  std::uint32_t beams_clipped = 0;      // beams that left the map (cells outside skipped)
  std::uint32_t endpoints_outside = 0;  // of the hits, endpoints outside the map (not marked)
  std::uint64_t cells_traversed = 0;    // cells visited along rays inside the map (incl. endpoints)
  std::uint64_t cells_updated = 0;      // distinct cells updated (each at most once per scan)
};

// Totals since construction.
struct GridTotals {
  std::uint64_t scans = 0;
  std::uint64_t scans_rejected = 0;
  std::uint64_t beams_invalid = 0;
  std::uint64_t beams_clipped = 0;
  std::uint64_t endpoints_outside = 0;
  std::uint64_t cells_traversed = 0;
  std::uint64_t cells_updated = 0;
};

class OccupancyGrid {
 public:
  // Precondition: config.validate() == "" (throws std::invalid_argument otherwise, at
  // construction only). Allocates width * height cells once.
  explicit OccupancyGrid(const GridConfig& config);
  ~OccupancyGrid();
  OccupancyGrid(OccupancyGrid&&) noexcept;
  OccupancyGrid& operator=(OccupancyGrid&&) noexcept;
  OccupancyGrid(const OccupancyGrid&) = delete;
  OccupancyGrid& operator=(const OccupancyGrid&) = delete;

  // Integrates one scan taken at robot pose `robot`. Never allocates, never throws; bad data is
  // skipped and counted in the result and in totals().
  [[nodiscard]] InsertStats insert_scan(const Pose2& robot, const ScanView& scan) noexcept;

  [[nodiscard]] const GridConfig& config() const noexcept { return config_; }
  [[nodiscard]] int width() const noexcept { return config_.width; }
  [[nodiscard]] int height() const noexcept { return config_.height; }
  [[nodiscard]] const GridTotals& totals() const noexcept { return totals_; }

  // World -> cell (floor convention above); false when outside the map.
  [[nodiscard]] bool world_to_cell(double x, double y, int& col, int& row) const noexcept;
  // Centre of cell (col, row) in the world frame [m].
  [[nodiscard]] double cell_center_x(int col) const noexcept {
    return config_.origin_x + (col + 0.5) * config_.resolution;
  }
  [[nodiscard]] double cell_center_y(int row) const noexcept {
    return config_.origin_y + (row + 0.5) * config_.resolution;
  }

  // Cell accessors; (col, row) must be inside the map.
  [[nodiscard]] bool observed(int col, int row) const noexcept {
    return (cells_[index(col, row)] & kObservedBit) != 0;
  }
  // Log-odds (natural log) of the cell; logit(prior) for unobserved cells.
  [[nodiscard]] float log_odds(int col, int row) const noexcept {
    return static_cast<float>(raw_log_odds(col, row)) / kLogOddsScale;
  }
  [[nodiscard]] std::int16_t raw_log_odds(int col, int row) const noexcept {
    return static_cast<std::int16_t>(cells_[index(col, row)] >> 2);
  }
  [[nodiscard]] CellState state(int col, int row) const noexcept;

  // Writes width*height ROS-style values (row-major, row 0 = lowest y): -1 unknown, else
  // round(100 * p). `out.size()` must be width*height; returns false (writes nothing) otherwise.
  [[nodiscard]] bool export_occupancy(std::span<std::int8_t> out) const noexcept;

  // Restores one cell (e.g. from a saved snapshot): observed with the given raw log-odds,
  // clamped. Out-of-map cells are ignored.
  void set_raw_log_odds(int col, int row, std::int16_t value) noexcept;
  // Forgets everything (all cells unknown), keeps the memory.
  void clear() noexcept;

  // The quantised sensor model actually applied (units of 1/kLogOddsScale).
  [[nodiscard]] std::int16_t hit_increment() const noexcept { return hit_inc_; }
  [[nodiscard]] std::int16_t miss_increment() const noexcept { return miss_inc_; }
  [[nodiscard]] std::int16_t clamp_min_raw() const noexcept { return lo_min_; }
  [[nodiscard]] std::int16_t clamp_max_raw() const noexcept { return lo_max_; }

 private:
  [[nodiscard]] std::size_t index(int col, int row) const noexcept {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(config_.width) +
           static_cast<std::size_t>(col);
  }
  static constexpr std::int16_t kObservedBit = 2;
  void next_scan_stamp() noexcept;
  // Traces free cells of the beam from sensor cell (c0, r0) to end cell (c1, r1), end cell
  // excluded, with config.traversal; (u0, v0) -> (u1, v1) is the segment in cell units (used by
  // the 4-connected traversals only). Returns true if the ray left the map.
  bool trace_free(double u0, double v0, double u1, double v1, int c0, int r0, int c1, int r1,
                  InsertStats& stats) noexcept;
  // Fast paths for rays inside the map, from linear index `start`; return the cells updated.
  template <bool kOnce>
  std::uint64_t walk8(std::size_t start, int c0, int r0, int c1, int r1) noexcept;
  // From linear index `start` with decision value d, n cells (d, n: bresenham.hpp LineSteps4).
  template <bool kOnce>
  std::uint64_t walk4(std::size_t start, std::int64_t d, int n, const LineSteps4& s) noexcept;
  // The once-per-scan 4-connected walk row by row (bresenham.hpp Line4Rows), each row's cells as
  // one run (free_run_update.hpp): no branch per visit. walk4_once: a whole beam inside the map
  // from linear index `start`. walk4_rows: `count` visits from cell p, which has k more x steps
  // in its row, t the decision value at the next y step; writes only within linear indices
  // [lo, hi) (its thread's range); a part of one row is k = count - 1 with any t and rows. Both
  // return the cells updated.
  std::uint64_t walk4_once(std::size_t start, const LineSteps4& s) noexcept;
  std::uint64_t walk4_rows(std::ptrdiff_t p, std::int64_t k, std::int64_t t, std::int64_t count,
                           const LineSteps4& s, const Line4Rows& rows, std::ptrdiff_t lo,
                           std::ptrdiff_t hi) noexcept;
  template <bool kOnce>
  std::uint64_t walk_dda(std::size_t start, double u0, double v0, double u1, double v1, int c0,
                         int r0, int c1, int r1) noexcept;
  bool mark_hit(int col, int row, InsertStats& stats) noexcept;

  // Multi-threaded insertion (config.threads > 1, kBresenham4, sensor inside the map). Worker w
  // owns the cells whose row-major index lies in [cut[w], cut[w + 1]): whole rows, plus part of
  // the row at either end of its range, so no two workers write the same cell and they share at
  // most the cache line at a cut. A 4-connected walk is monotone in y and runs along x within a
  // row, so each beam's visits in a worker's range are at most three runs, entered in closed
  // form (line4_state_entering_row, bresenham.hpp). The cuts split the scan's estimated walk
  // time (walk_cost in occupancy_grid.cpp: row runs and cell-by-cell walks cost differently)
  // about evenly (each beam spread evenly over its rows; within the cut row over the columns it
  // crosses there), also through the sensor's row, where a corridor puts most of a scan. Every
  // worker computes the end points and the cuts itself from the same inputs (identical results),
  // then marks the hits and walks the beams inside its range: nothing a worker reads was written
  // by another core during the scan. Beams that leave the map are traced on the calling thread
  // after the workers. The updates of one scan commute (once per scan: one miss per visited
  // cell; every visit: clamped sums of misses), so the map equals the one-thread map.
  struct Cut {
    std::int32_t row = 0, col = 0;  // first cell of a worker's range
  };
  // Per-scan inputs, written by insert_scan before the workers start.
  struct ScanJob {
    const ScanView* scan = nullptr;
    std::size_t nbeams = 0;
    double sx = 0.0, sy = 0.0;        // sensor position [m]
    double cos_s = 1.0, sin_s = 0.0;  // sensor heading
    double u0 = 0.0, v0 = 0.0;        // sensor position [cells]
    int c0 = 0, r0 = 0;               // sensor cell
    double free_limit = 0.0;          // [m] free length of a no-return beam
    double min_r = 0.0;               // [m] shortest valid reading
    double split[5] = {};             // worker w gets split[w] to split[w + 1] of the walk cost
  };
  // One worker's pass-1 results (sized at construction; index = beam).
  struct BeamBuffers {
    std::vector<std::int32_t> col, row;  // end cell
    std::vector<double> u, v;            // end point [cells] (not with kBresenham)
    std::vector<std::uint8_t> kind;      // 0 skip, 1 hit, 2 max-range (free only)
    std::vector<std::int32_t> cells;     // visits of a beam inside the map, -1 otherwise
    // Cut balancing: walk cost per row, then per column of a cut row, as offsets from the sensor
    // cell (difference arrays of 2 (max_range / resolution + 4) entries).
    std::vector<double> row_load, col_load;
    std::uint64_t visits = 0;                                      // sum of cells
    int box_cmin = 0, box_cmax = -1, box_rmin = 0, box_rmax = -1;  // end cells of traced beams
    std::size_t stride = 1;  // every stride-th beam sets the loads
    Cut cut[5] = {};         // worker w: cells from cut[w] up to (excluding) cut[w + 1]
  };
  struct alignas(64) WorkerShare {
    InsertStats stats;     // beam counts from pass 1; end cells marked; cells updated
    double work = 0.0;     // estimated cost of the runs walked in its range (walk_cost)
    double seconds = 0.0;  // time for its range (hits and walks)
  };
  static void scan_job(void* grid, int worker, int workers);
  void scan_worker(int worker) noexcept;
  void compute_beams(BeamBuffers& b, InsertStats& st) const noexcept;
  void plan_cuts(BeamBuffers& b) const noexcept;
  Cut cut_in_row(BeamBuffers& b, int row, double want) const noexcept;

  GridConfig config_;
  std::vector<std::int16_t> cells_;       // (log-odds << 2) | observed << 1 (bit 0 unused, 0)
  std::vector<std::int8_t> percent_lut_;  // export: raw log-odds - lo_min_ -> percent
  // Once-per-scan mode: per cell, the stamp (1..255) of the last scan that updated it.
  std::vector<std::uint8_t> stamps_;
  std::uint8_t scan_stamp_ = 0;
  // Cells [cmin, cmax] x [rmin, rmax] hold every stamp set since the last reset (empty if
  // cmin > cmax): next_scan_stamp clears only these on wrap-around.
  struct StampBox {
    int cmin = std::numeric_limits<int>::max(), cmax = -1;
    int rmin = std::numeric_limits<int>::max(), rmax = -1;
  };
  StampBox stamped_;
  void note_stamped(const BeamBuffers& b) noexcept;
  // beams_[w]: worker w's pass-1 results (one entry without threads).
  std::vector<BeamBuffers> beams_;
  // cos / sin of angle_min + i * angle_increment (sensor frame) for the last scan geometry seen:
  // valid for i < table_beams_ while the angles' bit patterns match.
  void update_beam_table(const ScanView& scan, std::size_t nbeams) noexcept;
  std::vector<double> beam_cos_;
  std::vector<double> beam_sin_;
  std::size_t table_beams_ = 0;
  std::uint32_t table_angle_min_ = 0;
  std::uint32_t table_angle_increment_ = 0;
  std::int16_t prior_raw_ = 0;
  std::int16_t hit_inc_ = 0;
  std::int16_t miss_inc_ = 0;
  std::int16_t lo_min_ = 0;
  std::int16_t lo_max_ = 0;
  std::int16_t occ_thres_raw_ = 0;
  bool once_ = true;                  // config.update_once_per_scan
  std::unique_ptr<WorkerPool> pool_;  // null: one thread
  std::vector<WorkerShare> shares_;
  std::vector<double> speed_;  // per worker: smoothed walk_cost per second, sets job_.split
  ScanJob job_;
  GridTotals totals_;
};

}  // namespace sextant::occupancy_grid
