#pragma once
// Counts messages missing from a periodic stream, from the gaps in their own timestamps (LCM
// carries no sequence numbers). Allocation-free, O(1) per stamp after the warm-up.
//
// The first kWarmup intervals decide whether the stream is periodic: sorted, their first and
// third quartiles must lie within ±kTolerance of their median, which becomes the period P.
// Then every interval d > 1.5 P, the warm-up's included, counts round(d / P) - 1 missing
// messages. An interval of more than kMaxGapPeriods periods, or a stamp that does not increase,
// is a restart of the stream (a new log, a paused sensor): it counts nothing and keeps P.
// After the warm-up the stream must stay periodic: intervals are taken in blocks of kBlock, and
// a block's gaps are added only once the block is complete with at least kOnPeriod of its
// intervals within ±kTolerance of P (so a count lags by at most kBlock - 1 messages); a block
// below that makes the stream aperiodic for good, its gaps not counted. A stream that is not
// periodic (the Intel log's laser and odometry come in bursts) therefore counts nothing after
// its first irregular block.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace sextant::runtime {

class StampGaps {
 public:
  static constexpr int kWarmup = 32;
  static constexpr double kTolerance = 0.25;
  static constexpr std::int64_t kMaxGapPeriods = 100;
  static constexpr int kBlock = 16;
  static constexpr double kOnPeriod = 0.75;

  void add(std::int64_t utime) noexcept {
    if (!started_) {
      started_ = true;
      last_ = utime;
      return;
    }
    // Stamps come from the wire and may be anything: the interval without signed overflow,
    // saturated at INT64_MAX (a restart below, like any interval beyond kMaxGapPeriods).
    const bool increasing = utime > last_;
    const std::uint64_t span =
        static_cast<std::uint64_t>(utime) - static_cast<std::uint64_t>(last_);
    last_ = utime;
    if (!increasing) return;
    const std::int64_t d =
        span > static_cast<std::uint64_t>(INT64_MAX) ? INT64_MAX : static_cast<std::int64_t>(span);
    if (period_ == 0) {
      if (aperiodic_) return;
      warm_[static_cast<std::size_t>(n_++)] = d;
      if (n_ == kWarmup) decide();
      return;
    }
    if (aperiodic_) return;
    pending_ += missing(d);
    if (std::abs(static_cast<double>(d) - static_cast<double>(period_)) <=
        kTolerance * static_cast<double>(period_))
      ++block_on_;
    if (++block_n_ < kBlock) return;
    if (block_on_ >= kOnPeriod * kBlock)
      gaps_ += pending_;
    else
      aperiodic_ = true;
    pending_ = 0;
    block_n_ = block_on_ = 0;
  }

  [[nodiscard]] std::int64_t gaps() const noexcept { return gaps_; }
  [[nodiscard]] std::int64_t period() const noexcept { return period_; }  // [us]; 0 = none
  [[nodiscard]] bool aperiodic() const noexcept { return aperiodic_; }

 private:
  void decide() noexcept {
    std::sort(warm_.begin(), warm_.end());
    const double median = 0.5 * (static_cast<double>(warm_[kWarmup / 2 - 1]) +
                                 static_cast<double>(warm_[kWarmup / 2]));
    const auto lo = static_cast<double>(warm_[kWarmup / 4]);
    const auto hi = static_cast<double>(warm_[kWarmup - 1 - kWarmup / 4]);
    if (lo >= (1.0 - kTolerance) * median && hi <= (1.0 + kTolerance) * median) {
      period_ = std::llround(median);
      for (std::int64_t d : warm_) gaps_ += missing(d);  // the warm-up's own gaps
    } else {
      aperiodic_ = true;
    }
  }

  [[nodiscard]] std::int64_t missing(std::int64_t d) const noexcept {
    const auto dd = static_cast<double>(d), p = static_cast<double>(period_);
    if (2.0 * dd <= 3.0 * p || dd > static_cast<double>(kMaxGapPeriods) * p) return 0;
    return std::llround(dd / p) - 1;
  }

  std::array<std::int64_t, kWarmup> warm_{};
  int n_ = 0;
  bool started_ = false;
  bool aperiodic_ = false;
  std::int64_t last_ = 0;
  std::int64_t period_ = 0;
  std::int64_t gaps_ = 0;
  std::int64_t pending_ = 0;  // gaps of the current, incomplete block
  int block_n_ = 0;
  int block_on_ = 0;
};

}  // namespace sextant::runtime
