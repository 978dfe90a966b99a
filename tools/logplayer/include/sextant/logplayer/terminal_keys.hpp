#pragma once
// Single keys from a terminal on stdin: raw mode (no line buffering, no echo) while alive,
// the saved termios restored by the destructor. The player stops on SIGINT/SIGTERM through a
// flag and unwinds normally, so the terminal is restored on those signals too.
#include <termios.h>

#include <cstdint>

namespace sextant::logplayer {

class TerminalKeys {
 public:
  // Enables raw mode on `fd` when `enable` and fd is a terminal; otherwise inactive.
  TerminalKeys(int fd, bool enable);
  ~TerminalKeys();
  TerminalKeys(const TerminalKeys&) = delete;
  TerminalKeys& operator=(const TerminalKeys&) = delete;

  [[nodiscard]] bool active() const noexcept { return active_; }
  // Waits up to timeout_ns for a key (ppoll; interrupted by signals). Returns the key or -1.
  [[nodiscard]] int wait_key(std::int64_t timeout_ns) const noexcept;

 private:
  int fd_;
  bool active_ = false;
  termios saved_{};
};

}  // namespace sextant::logplayer
