#pragma once
// Recent-window latency statistics for daemon_status_t: a fixed-size ring buffer of the last
// `capacity` samples (p50/p99 over that window) plus the maximum since start.
// All memory is allocated in the constructor; add() and percentiles() never allocate.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sextant::runtime {

class LatencyWindow {
 public:
  // capacity: samples kept (>= 1). Default 1024: about 25 s of 40 Hz scans, enough for a
  // stable p99 (~10 samples above it) while still reflecting the recent state.
  explicit LatencyWindow(std::size_t capacity = 1024);

  // One sample [us]; negative values (clock steps) are clamped to 0.
  void add(double latency_us) noexcept;

  struct Summary {
    double p50 = 0.0;  // [us] median of the window (0 when empty)
    double p99 = 0.0;  // [us] 99th percentile of the window, nearest-rank (0 when empty)
    double max = 0.0;  // [us] since start or the last clear()
  };
  // Nearest-rank percentiles: the value of rank ceil(p * n) among the n samples, sorted.
  [[nodiscard]] Summary summary() noexcept;

  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return ring_.size(); }
  void clear() noexcept;

 private:
  std::vector<double> ring_;
  std::vector<double> scratch_;  // sorted copy for the percentiles, same capacity
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  double max_ = 0.0;
};

}  // namespace sextant::runtime
