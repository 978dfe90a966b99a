#include "sextant/logplayer/replay_clock.hpp"

#include <sched.h>
#include <time.h>

#include <cerrno>
#include <cstring>

namespace sextant::logplayer {

std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

bool request_realtime_priority(std::string& why) noexcept {
  sched_param p{};
  p.sched_priority = sched_get_priority_min(SCHED_FIFO) + 10;
  if (sched_setscheduler(0, SCHED_FIFO, &p) == 0) return true;
  try {
    why = std::string("SCHED_FIFO refused: ") + std::strerror(errno) + " (needs CAP_SYS_NICE)";
  } catch (...) {
  }
  return false;
}

bool sleep_until(std::int64_t deadline_ns, std::int64_t spin_ns,
                 const std::atomic<bool>& stop) noexcept {
  const std::int64_t wake = deadline_ns - spin_ns;
  while (monotonic_now_ns() < wake) {
    if (stop.load(std::memory_order_relaxed)) return false;
    timespec ts{};
    ts.tv_sec = wake / 1'000'000'000;
    ts.tv_nsec = wake % 1'000'000'000;
    int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (rc != 0 && rc != EINTR) break;  // EINVAL cannot happen for a valid timespec; spin then
  }
  while (monotonic_now_ns() < deadline_ns) {
    if (stop.load(std::memory_order_relaxed)) return false;
  }
  return !stop.load(std::memory_order_relaxed);
}

}  // namespace sextant::logplayer
