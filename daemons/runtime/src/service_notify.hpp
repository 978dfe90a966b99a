#pragma once
// systemd service notification (sd_notify(3)) for the live loop: READY=1 once the loop runs,
// WATCHDOG=1 at half the unit's WatchdogSec while it keeps running, STOPPING=1 at shutdown.
// Without a service manager ($NOTIFY_SOCKET unset: a shell, sextant-launch, tests, lockstep
// replay) every call is a no-op. The watchdog ping is sent from the thread that runs the loop,
// so a loop stuck in a handler stops the pings and systemd restarts the daemon (WatchdogSec,
// Restart=on-failure; systemd.service(5)).
#include <cstdint>

namespace sextant::runtime {

class ServiceNotifier {
 public:
  // Reads $NOTIFY_SOCKET and $WATCHDOG_USEC/$WATCHDOG_PID (sd_watchdog_enabled(3)).
  ServiceNotifier() noexcept;

  void ready() noexcept;
  // Call on every loop iteration with the steady clock [us]: pings when half the watchdog
  // interval has passed since the last ping.
  void tick(std::int64_t steady_us) noexcept;
  void stopping() noexcept;

  [[nodiscard]] std::int64_t watchdog_interval_us() const noexcept { return watchdog_us_; }

 private:
  bool enabled_ = false;           // a service manager listens
  std::int64_t watchdog_us_ = 0;   // 0: no watchdog
  std::int64_t last_ping_us_ = 0;  // steady clock of the last WATCHDOG=1
  bool ready_sent_ = false;
};

}  // namespace sextant::runtime
