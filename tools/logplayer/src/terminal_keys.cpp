#include "sextant/logplayer/terminal_keys.hpp"

#include <poll.h>
#include <unistd.h>

#include <ctime>

namespace sextant::logplayer {

TerminalKeys::TerminalKeys(int fd, bool enable) : fd_(fd) {
  if (!enable || isatty(fd) != 1 || tcgetattr(fd, &saved_) != 0) return;
  termios raw = saved_;
  raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
  raw.c_cc[VMIN] = 0;
  raw.c_cc[VTIME] = 0;
  active_ = tcsetattr(fd, TCSANOW, &raw) == 0;
}

TerminalKeys::~TerminalKeys() {
  if (active_) tcsetattr(fd_, TCSANOW, &saved_);
}

int TerminalKeys::wait_key(std::int64_t timeout_ns) const noexcept {
  if (!active_) return -1;
  if (timeout_ns < 0) timeout_ns = 0;
  pollfd p{fd_, POLLIN, 0};
  timespec ts{static_cast<time_t>(timeout_ns / 1'000'000'000),
              static_cast<long>(timeout_ns % 1'000'000'000)};
  if (ppoll(&p, 1, &ts, nullptr) <= 0 || (p.revents & POLLIN) == 0) return -1;
  unsigned char c = 0;
  return read(fd_, &c, 1) == 1 ? c : -1;
}

}  // namespace sextant::logplayer
