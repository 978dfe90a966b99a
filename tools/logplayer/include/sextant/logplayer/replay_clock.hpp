#pragma once
// Pacing on CLOCK_MONOTONIC: log time utime maps to wall time
//   deadline(utime) = anchor_ns + (utime - anchor_utime) * 1000 / speed      [ns]
// and a message is published when its deadline arrives: clock_nanosleep(TIMER_ABSTIME) until
// `spin_ns` before the deadline (scheduler wake-up jitter is tens of microseconds), then a busy
// wait on clock_gettime for the rest, so publish times do not drift and are not late by the
// sleep's slack. Re-anchoring (after a pause, a single step or a speed change) restarts the
// schedule at the next message.
#include <atomic>
#include <cstdint>
#include <string>

namespace sextant::logplayer {

[[nodiscard]] std::int64_t monotonic_now_ns() noexcept;

class ReplayClock {
 public:
  explicit ReplayClock(double speed) : speed_(speed) {}
  void anchor(std::int64_t utime, std::int64_t now_ns) noexcept {
    anchor_utime_ = utime;
    anchor_ns_ = now_ns;
    anchored_ = true;
  }
  [[nodiscard]] bool anchored() const noexcept { return anchored_; }
  void unanchor() noexcept { anchored_ = false; }
  [[nodiscard]] double speed() const noexcept { return speed_; }
  void set_speed(double s) noexcept {
    speed_ = s;
    anchored_ = false;
  }
  // Wall deadline of `utime`; with speed 0 (as fast as possible) it is always "now or earlier".
  [[nodiscard]] std::int64_t deadline_ns(std::int64_t utime) const noexcept {
    if (speed_ <= 0.0) return anchor_ns_;
    return anchor_ns_ +
           static_cast<std::int64_t>(static_cast<double>(utime - anchor_utime_) * 1000.0 / speed_);
  }

 private:
  double speed_;
  std::int64_t anchor_utime_ = 0;
  std::int64_t anchor_ns_ = 0;
  bool anchored_ = false;
};

// Sleeps until deadline_ns (monotonic): absolute clock_nanosleep to deadline - spin_ns, then spins.
// Returns early (false) when `stop` becomes true (a signal interrupts the sleep with EINTR).
// Asks for SCHED_FIFO (priority min + 10) for the calling thread, so a loaded machine's
// time-sharing scheduler does not delay wake-ups by milliseconds. Needs CAP_SYS_NICE; returns false
// and the reason otherwise (the caller keeps running at normal priority).
[[nodiscard]] bool request_realtime_priority(std::string& why) noexcept;

[[nodiscard]] bool sleep_until(std::int64_t deadline_ns, std::int64_t spin_ns,
                               const std::atomic<bool>& stop) noexcept;

}  // namespace sextant::logplayer
