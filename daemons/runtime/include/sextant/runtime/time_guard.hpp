#pragma once
// sextant::runtime::TimeGuard: the time-jump policy of one input channel, applied by the
// runtime to every message that has an `int64_t utime` before its handler sees it.
//
// The input's time base is the stamp of the last message passed on. A stamp farther than
// `window_us` from it (forward or backward) is a jump; the message is held back instead of
// being handed to the daemon, whose own buffers (pose rings, "time not increasing" checks)
// would otherwise be blocked by it for the rest of the run. The next message decides:
//  * within the window of the held stamp: the clock really jumped (a clock step, a log spliced
//    from two runs). kConfirmed: the held message, then this one, are passed on, and the time
//    base moves to the new time (the runtime calls the daemon's on_time_jump hooks first, as
//    amcl and robot_localization reset their filters on a jump back);
//  * within the window of the old time base: the held stamp was a single absurd one (3 h ahead,
//    INT64_MAX, a stale replay). kOutlier: it is discarded, this one passes;
//  * neither: this one is held in its place (kHold again; the previous one is discarded).
// Stamp differences are computed without overflow for any int64 values. window_us <= 0
// disables the guard (every message passes).
#include <cstdint>

namespace sextant::runtime {

class TimeGuard {
 public:
  enum class Verdict {
    kPass,       // hand this message to the daemon
    kHold,       // a jump: keep this message back (a previously held one is discarded)
    kConfirmed,  // the held message and this one go to the daemon, in that order
    kOutlier,    // the held message is discarded; this one goes to the daemon
  };

  // |a - b| for any int64 values.
  [[nodiscard]] static constexpr std::uint64_t distance(std::int64_t a, std::int64_t b) noexcept {
    return a > b ? static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b)
                 : static_cast<std::uint64_t>(b) - static_cast<std::uint64_t>(a);
  }

  [[nodiscard]] Verdict admit(std::int64_t utime, std::int64_t window_us) noexcept {
    if (window_us <= 0 || !has_base_) {
      base_ = utime;
      has_base_ = true;
      return Verdict::kPass;
    }
    const auto window = static_cast<std::uint64_t>(window_us);
    if (holding_) {
      if (distance(utime, held_) <= window) {
        holding_ = false;
        previous_base_ = base_;
        base_ = utime;
        return Verdict::kConfirmed;
      }
      if (distance(utime, base_) <= window) {
        holding_ = false;
        base_ = utime;
        return Verdict::kOutlier;
      }
      held_ = utime;
      return Verdict::kHold;
    }
    if (distance(utime, base_) <= window) {
      base_ = utime;
      return Verdict::kPass;
    }
    holding_ = true;
    held_ = utime;
    return Verdict::kHold;
  }

  [[nodiscard]] bool holding() const noexcept { return holding_; }
  [[nodiscard]] std::int64_t held_utime() const noexcept { return held_; }
  // [us] stamp of the last message passed on (after kConfirmed: of the confirming one).
  [[nodiscard]] std::int64_t base() const noexcept { return base_; }
  // [us] the time base before the last kConfirmed jump.
  [[nodiscard]] std::int64_t previous_base() const noexcept { return previous_base_; }

 private:
  bool has_base_ = false;
  bool holding_ = false;
  std::int64_t base_ = 0;
  std::int64_t held_ = 0;
  std::int64_t previous_base_ = 0;
};

}  // namespace sextant::runtime
