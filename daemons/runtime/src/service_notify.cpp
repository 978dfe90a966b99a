#include "service_notify.hpp"

#include <systemd/sd-daemon.h>

#include <cstdlib>

namespace sextant::runtime {

ServiceNotifier::ServiceNotifier() noexcept {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  enabled_ = socket != nullptr && socket[0] != '\0';
  std::uint64_t usec = 0;
  // 0 = WatchdogSec unset or meant for another process (WATCHDOG_PID); < 0 = malformed.
  if (enabled_ && sd_watchdog_enabled(0, &usec) > 0) watchdog_us_ = static_cast<std::int64_t>(usec);
}

void ServiceNotifier::ready() noexcept {
  if (!enabled_ || ready_sent_) return;
  ready_sent_ = true;
  sd_notify(0, "READY=1");
}

void ServiceNotifier::tick(std::int64_t steady_us) noexcept {
  if (watchdog_us_ <= 0) return;
  if (steady_us - last_ping_us_ < watchdog_us_ / 2) return;
  last_ping_us_ = steady_us;
  sd_notify(0, "WATCHDOG=1");
}

void ServiceNotifier::stopping() noexcept {
  if (enabled_) sd_notify(0, "STOPPING=1");
}

}  // namespace sextant::runtime
