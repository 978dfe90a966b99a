#pragma once
// sextant::runtime::TimeGuard: the time-jump policy of one input channel, applied by the
// runtime to every message that has an `int64_t utime` before its handler sees it.
//
// The input's time base is the stamp of the last message passed on (and when it was received).
// A stamp farther than `window_us` from it is a jump, except a forward step matched by the time
// that passed at the receiver (within the window): a channel that was quiet for a while (an
// operator request minutes after the last, odometry sent only while moving) is not a jump. A
// jump is held back instead of being handed to the daemon, whose own buffers (pose rings,
// "time not increasing" checks) would otherwise be blocked by it for the rest of the run. The
// next message decides (the same rule: within the window, or a forward step the receiver's
// clock matches):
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

  // `recv_utime` [us]: when the message arrived (live: the receive clock; lockstep: the log's
  // event time). Without it (the two-argument form) only stamp distances count.
  [[nodiscard]] Verdict admit(std::int64_t utime, std::int64_t recv_utime,
                              std::int64_t window_us) noexcept {
    return admit_impl(utime, recv_utime, true, window_us);
  }
  [[nodiscard]] Verdict admit(std::int64_t utime, std::int64_t window_us) noexcept {
    return admit_impl(utime, 0, false, window_us);
  }

  [[nodiscard]] bool holding() const noexcept { return holding_; }
  [[nodiscard]] std::int64_t held_utime() const noexcept { return held_; }
  // [us] stamp of the last message passed on (after kConfirmed: of the confirming one).
  [[nodiscard]] std::int64_t base() const noexcept { return base_; }
  // [us] the time base before the last kConfirmed jump.
  [[nodiscard]] std::int64_t previous_base() const noexcept { return previous_base_; }

 private:
  [[nodiscard]] Verdict admit_impl(std::int64_t utime, std::int64_t recv, bool have_recv,
                                   std::int64_t window_us) noexcept {
    have_recv_now_ = have_recv;
    if (window_us <= 0 || !has_base_) {
      set_base(utime, recv);
      return Verdict::kPass;
    }
    const auto window = static_cast<std::uint64_t>(window_us);
    // Near the reference stamp s0, or a forward step from it that the receiver's clock matches.
    const auto near = [&](std::int64_t s0, std::int64_t r0, bool have_r0) {
      if (distance(utime, s0) <= window) return true;
      if (!have_recv || !have_r0 || utime < s0) return false;
      const double lag = (static_cast<double>(utime) - static_cast<double>(s0)) -
                         (static_cast<double>(recv) - static_cast<double>(r0));
      return lag <= static_cast<double>(window_us) && lag >= -static_cast<double>(window_us);
    };
    if (holding_) {
      if (near(held_, held_recv_, held_have_recv_)) {
        holding_ = false;
        previous_base_ = base_;
        set_base(utime, recv);
        return Verdict::kConfirmed;
      }
      if (near(base_, base_recv_, base_have_recv_)) {
        holding_ = false;
        set_base(utime, recv);
        return Verdict::kOutlier;
      }
      hold(utime, recv);
      return Verdict::kHold;
    }
    if (near(base_, base_recv_, base_have_recv_)) {
      set_base(utime, recv);
      return Verdict::kPass;
    }
    holding_ = true;
    hold(utime, recv);
    return Verdict::kHold;
  }
  void set_base(std::int64_t utime, std::int64_t recv) noexcept {
    base_ = utime;
    base_recv_ = recv;
    base_have_recv_ = have_recv_now_;
    has_base_ = true;
  }
  void hold(std::int64_t utime, std::int64_t recv) noexcept {
    held_ = utime;
    held_recv_ = recv;
    held_have_recv_ = have_recv_now_;
  }

  bool has_base_ = false;
  bool holding_ = false;
  std::int64_t base_ = 0;
  std::int64_t held_ = 0;
  std::int64_t previous_base_ = 0;
  std::int64_t base_recv_ = 0, held_recv_ = 0;
  bool base_have_recv_ = false, held_have_recv_ = false;
  bool have_recv_now_ = false;  // whether the message being admitted came with a receive time
};

}  // namespace sextant::runtime
