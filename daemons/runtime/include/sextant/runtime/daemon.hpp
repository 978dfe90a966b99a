#pragma once
// sextant::runtime::Daemon: the process shell every Sextant daemon (tracker, mapper, localizer,
// icp-odometry) runs in. It owns configuration, the LCM transport, typed subscriptions that
// decode into one reused message object each, publishers that encode into one reused buffer
// each, periodic timers, shutdown hooks, the status message and the lockstep replay mode.
//
// Life cycle (see README.md for a complete example):
//   MyConfig cfg;                                  // plain struct, in-class defaults
//   sextant::io::ParamTable params;          // bind cfg's fields
//   params.add("gate", "chi2 gate", &cfg.gate, 0.0, 100.0);
//   sextant::runtime::Daemon daemon("tracker", params);   // adds the built-in parameters
//   if (auto rc = daemon.configure(argc, argv, [&] { return cfg.core.validate(); })) return *rc;
//   auto pub = daemon.publisher<sextant::track_state_t>(cfg.track_channel);
//   daemon.subscribe<sextant::ball_detections_t>(cfg.detections_channel,
//       [&](const sextant::ball_detections_t& msg) { ...; pub.publish(out); });
//   daemon.on_shutdown([&] { save(); });
//   return daemon.run();                          // 0 on SIGINT/SIGTERM or end of replay
//
// Modes:
//  * live: LCM from `lcm_url` ("" = LCM default / $LCM_DEFAULT_URL; udpm://..., memq://,
//    file:///path.lcm?speed=0 all work). The loop waits in handleTimeout() and runs timers on the
//    timeout path; SIGINT/SIGTERM (sigaction, the handler only sets an atomic flag) stop it.
//  * lockstep (`replay_in` set): no network. The runtime reads the LCM event log `replay_in`
//    and dispatches every event, in order, to the subscriptions of its channel (no drops, no
//    queue); everything published goes to the LCM event log `replay_out` (if set) stamped with
//    the timestamp of the input event being processed. Timers run on log time. Status contains
//    no wall-clock-dependent value (pid 0, latencies 0, uptime and utime from log time), so two
//    runs over the same input give byte-identical output logs. The run ends at the end of the
//    input log (or on a signal), then shutdown hooks run and a final status is written.
//
// Threading: everything (handlers, timers, hooks) runs on the thread that calls run()/poll().
// The only thing another thread or a signal may do is request_stop(). Allocation accounting
// counts every thread of the process while a handler runs (a core's worker threads included).
//
// Errors: configure() returns an exit code for bad configuration (2) with a message on stderr
// naming the file/line and parameter. At run time nothing in a message is fatal: a payload that
// fails to decode (truncated, garbled, wrong fingerprint, trailing bytes) is counted as dropped +
// decode_error on its channel; a handler exception is counted as a drop and becomes last_error.
// For the sextant lcmtypes every payload is checked structurally before decoding
// (wire_guard.hpp), so a corrupted array count can neither crash nor bloat the daemon.
// Time: a message whose utime is more than `time_jump_window` from its input's previous stamp
// is held back until the next message shows whether the clock jumped or the stamp was absurd
// (time_guard.hpp); jumps are counted per input (ChannelCounters::time_jumps, "time_jumps=" in
// the status detail) and reported in last_error. An allocation failure escaping start-up is a
// message and exit code 2.
#include <atomic>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <sextant/daemon_status_t.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "sextant/io/params.hpp"
#include "sextant/runtime/array_sizes.hpp"
#include "sextant/runtime/time_guard.hpp"
#include "sextant/runtime/wire_guard.hpp"

typedef struct _lcm_t lcm_t;  // from <lcm/lcm.h>

namespace sextant::runtime {

// Built-in parameters every daemon has (added to the daemon's table by the Daemon constructor).
struct RuntimeConfig {
  // LCM URL; "" = LCM's default ($LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0).
  std::string lcm_url;
  // Channel of sextant::daemon_status_t. Project convention: one status channel for every daemon.
  std::string status_channel = "SEXTANT_STATUS";
  // [s] status publication period; 1 Hz is the project convention.
  double status_period = 1.0;
  // Lockstep replay: input LCM event log ("" = live mode) and output log ("" = discard outputs).
  std::string replay_in;
  std::string replay_out;
  // Lockstep: also copy every input event to replay_out (before the outputs it causes), so that
  // the output log can feed the next daemon of a pipeline.
  bool replay_passthrough = false;
  // Messages per input channel before handler allocations count as steady-state ones: the first
  // messages legitimately grow reused buffers to their working size.
  int alloc_warmup = 20;
  // LCM per-subscription queue bound in messages (live mode); LCM 1.3's own default is 30.
  int queue_capacity = 30;
  // [s] largest stamp step of one input treated as continuous time (TimeGuard, time_guard.hpp);
  // 0 = off. 30 s: above the longest gap in the recorded data the daemons replay (13.8 s
  // between two scans of intel-corrected.log; fr079 2.3 s, intel.clf 2.7 s), so real logs pass
  // untouched, and it bounds how long a clock step back can block an input's own "newer than
  // the last stamp" checks.
  double time_jump_window = 30.0;
};

// A confirmed time jump on one input (Daemon::on_time_jump).
struct TimeJump {
  std::string_view channel;  // valid during the call only
  std::int64_t from_utime;   // [us] the input's time base before the jump
  std::int64_t to_utime;     // [us] the first stamp of the new time base
};

// What a handler reports about one message.
enum class Outcome {
  kProcessed,  // used; counts in `processed` and in the latency statistics
  kDropped,    // rejected for its content (NaN ranges, wrong frame...): counted as dropped
};

// Per-message context passed to handlers that take two arguments.
struct Event {
  std::string_view channel;  // the channel it arrived on (valid during the call only)
  std::int64_t recv_utime;   // [us] live: LCM receive time (wall clock); lockstep: log timestamp
  std::size_t size;          // [bytes] payload size
};

// Counters of one channel, cumulative since start (mirrors sextant::channel_stats_t).
struct ChannelCounters {
  std::string channel;
  bool subscribed = false;         // true for inputs, false for outputs
  std::int64_t messages = 0;       // inputs: payloads received (incl. dropped); outputs: published
  std::int64_t dropped = 0;        // inputs: not processed; outputs: publish failures
  std::int64_t decode_errors = 0;  // inputs: of `dropped`, those that failed to decode
  std::int64_t bytes = 0;          // payload bytes received / published
  std::int64_t time_jumps = 0;     // inputs: stamps beyond time_jump_window held back (TimeGuard)
  // Inputs, live mode only (queue_admission.cpp): payloads discarded because this
  // subscription's queue was full, and payloads missing before LCM, from gaps in a periodic
  // leading utime.
  std::int64_t queue_lost = 0;
  std::int64_t stamp_gaps = 0;
};

class Daemon;

namespace detail {
// Type-erased subscription: decodes into its own reused message object, then calls the handler.
class SubscriptionBase {
 public:
  enum class Result { kProcessed, kDropped, kDecodeError };
  virtual ~SubscriptionBase() = default;
  // Decodes the raw payload data/size into the subscription's message. Never throws.
  [[nodiscard]] virtual bool decode(const void* data, int size) = 0;
  // The decoded message's `utime` [us]; false when its type has none.
  [[nodiscard]] virtual bool stamp(std::int64_t& utime) const = 0;
  // Calls the handler on the decoded message. Never throws (handler exceptions become
  // kDropped + `error`).
  [[nodiscard]] virtual Result handle(const Event& event, std::string& error) = 0;
  // decode() then handle().
  [[nodiscard]] Result dispatch(const void* data, int size, const Event& event,
                                std::string& error) {
    return decode(data, size) ? handle(event, error) : Result::kDecodeError;
  }
  // True if the type's first field is an int64 (the lcmtypes' `utime`), read raw for the
  // stamp-gap count.
  [[nodiscard]] virtual bool leading_utime() const noexcept { return false; }
};

template <class Msg>
concept HasUtime = requires(const Msg& m) {
  { m.utime } -> std::convertible_to<std::int64_t>;
};

// True if a wire layout (wire_guard.hpp) starts with an i64 field.
constexpr bool layout_leads_with_i64(const char* layout) noexcept {
  return layout != nullptr && layout[0] == 'i' && layout[1] == '6' && layout[2] == '4' &&
         (layout[3] == ' ' || layout[3] == '\0');
}

template <class Msg, class F>
class TypedSubscription final : public SubscriptionBase {
 public:
  explicit TypedSubscription(F handler) : handler_(std::move(handler)) {}

  [[nodiscard]] bool leading_utime() const noexcept override {
    return layout_leads_with_i64(WireLayout<Msg>::value);
  }

  // The reused message, for Daemon::subscribe()'s preallocation hook only.
  Msg& message() noexcept { return msg_; }

  bool decode(const void* data, int size) override {
    // Structural pre-check (wire_guard.hpp): the generated decoder trusts array counts.
    if constexpr (WireLayout<Msg>::value != nullptr) {
      if (!wire_ok(WireLayout<Msg>::value, data, size)) return false;
    }
    pool_.before_decode(msg_, data, size);
    try {
      // Decoding into the same object every time keeps vector/string capacity: once the
      // largest message has been seen, decode allocates nothing. A payload must be consumed
      // exactly: trailing bytes mean a garbled or mis-typed message.
      if (msg_.decode(data, 0, size) != size) return false;
      fit_array_sizes(msg_);  // an empty array must not leave the previous message's elements
    } catch (...) {
      // LCM 1.3's generated decoders throw std::length_error on negative lengths.
      return false;
    }
    return true;
  }

  bool stamp(std::int64_t& utime) const override {
    if constexpr (HasUtime<Msg>) {
      utime = static_cast<std::int64_t>(msg_.utime);
      return true;
    } else {
      return false;
    }
  }

  Result handle(const Event& event, std::string& error) override {
    try {
      if constexpr (std::is_invocable_v<F&, const Msg&, const Event&>) {
        return invoke([&]() -> decltype(auto) { return handler_(std::as_const(msg_), event); });
      } else {
        static_assert(std::is_invocable_v<F&, const Msg&>,
                      "handler must be callable as f(const Msg&) or f(const Msg&, const Event&)");
        return invoke([&]() -> decltype(auto) { return handler_(std::as_const(msg_)); });
      }
    } catch (const std::exception& e) {
      error.assign(e.what());
      return Result::kDropped;
    } catch (...) {
      error.assign("handler threw a non-std exception");
      return Result::kDropped;
    }
  }

 private:
  // Maps the handler's return value (void / bool / Outcome) to a Result.
  template <class Call>
  static Result invoke(Call&& call) {
    using R = std::decay_t<decltype(call())>;
    if constexpr (std::is_void_v<R>) {
      call();
      return Result::kProcessed;
    } else if constexpr (std::is_same_v<R, Outcome>) {
      return call() == Outcome::kProcessed ? Result::kProcessed : Result::kDropped;
    } else {
      static_assert(std::is_same_v<R, bool>,
                    "handler must return void, bool (true = processed) or Outcome");
      return call() ? Result::kProcessed : Result::kDropped;
    }
  }

  Msg msg_{};             // value-initialised: no indeterminate scalars before the first decode
  DecodePool<Msg> pool_;  // keeps nested-array elements across decodes (array_sizes.hpp)
  F handler_;
};
}  // namespace detail

// A handle to one output channel; cheap to copy. Encodes into the channel's reused byte buffer
// (grown only when a message is larger than any before), then publishes on LCM (live) or writes
// to `replay_out` (lockstep). A default-constructed Publisher publishes nothing.
template <class Msg>
class Publisher {
 public:
  Publisher() = default;
  // Returns true when the message went out; failures are counted as `dropped` on the channel.
  bool publish(const Msg& msg);

 private:
  friend class Daemon;
  Publisher(Daemon* daemon, std::size_t channel) : daemon_(daemon), channel_(channel) {}
  Daemon* daemon_ = nullptr;
  std::size_t channel_ = 0;
};

class Daemon {
 public:
  // `name` goes into daemon_status_t::name and messages. Adds the RuntimeConfig entries to
  // `params` (which must outlive the daemon).
  Daemon(std::string name, io::ParamTable& params);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // One or two sentences printed by --help under the usage line (call before configure()).
  void set_description(std::string text) { description_ = std::move(text); }

  // Parses --config FILE and command-line overrides, prints --help / --print-config, runs the
  // daemon's own `validate` (returns "" or an error naming the field), opens the transport
  // (LCM, or the replay logs), installs the SIGINT/SIGTERM handlers, then prints the
  // "effective config: ..." line on stderr.
  // Returns std::nullopt to go on, or the process exit code: 0 after --help/--print-config,
  // 2 for any configuration error (message on stderr).
  [[nodiscard]] std::optional<int> configure(int argc, const char* const* argv,
                                             const std::function<std::string()>& validate = {});

  // Subscribes a handler to `channel` (call after configure(), before run()). Msg is an
  // lcm-gen C++ type; the daemon owns one Msg for this subscription, reused for every message.
  // Handler: f(const Msg&) or f(const Msg&, const Event&), returning void (processed), bool
  // (true = processed, false = dropped) or Outcome. The message reference is valid during
  // the call only.
  template <class Msg, class F>
  void subscribe(std::string_view channel, F&& handler) {
    subscribe<Msg>(channel, std::forward<F>(handler), [](Msg&) {});
  }

  // The same, with `preallocate(Msg&)` called once on the subscription's message before the
  // first decode: reserve the arrays and strings to their configured maxima there, so no
  // message after start-up grows them (a vector grown from an empty array by decode() gets
  // exactly the capacity it needs, so without this a later, larger message allocates).
  template <class Msg, class F, class P>
  void subscribe(std::string_view channel, F&& handler, P&& preallocate) {
    using Sub = detail::TypedSubscription<Msg, std::decay_t<F>>;
    if constexpr (WireLayout<Msg>::value != nullptr) {
      // A layout that disagrees with the generated code would drop every message: refuse it
      // (lcmtypes changed without wire_guard.hpp following).
      const Msg probe{};
      std::vector<std::uint8_t> buf(static_cast<std::size_t>(probe.getEncodedSize()));
      probe.encode(buf.data(), 0, static_cast<int>(buf.size()));
      if (!wire_ok(WireLayout<Msg>::value, buf.data(), static_cast<long>(buf.size())))
        throw std::logic_error(std::string("wire_guard.hpp: layout of ") + Msg::getTypeName() +
                               " does not match its encoding");
    }
    auto sub = std::make_unique<Sub>(std::forward<F>(handler));
    std::forward<P>(preallocate)(sub->message());
    add_subscription(channel, std::move(sub));
  }

  // An output channel (call after configure()). Several publishers of one channel share its
  // counters and buffer.
  template <class Msg>
  [[nodiscard]] Publisher<Msg> publisher(std::string_view channel) {
    return Publisher<Msg>(this, add_output(channel));
  }

  // A periodic timer, `period_s` in (0, 1e9) [s] (else std::invalid_argument), called with the
  // daemon time now_utime() [us]: live on wall-clock time; in lockstep on log time (before the
  // first input event at or past its due time). A timer that fell behind fires once, then is
  // rescheduled on its period grid (no burst of catch-up calls).
  void every(double period_s, std::function<void(std::int64_t now_utime)> fn);

  // Hooks run in registration order when the runtime confirms a time jump on an input
  // (time_guard.hpp), before the first message of the new time base is handled: reset what
  // depends on that input's time (pose buffers, "newest stamp" checks). Exceptions become
  // last_error.
  void on_time_jump(std::function<void(const TimeJump&)> hook);

  // Hooks run in registration order when the loop ends (signal, end of replay, request_stop),
  // before the final status (e.g. the mapper's final map save). Exceptions become last_error.
  void on_shutdown(std::function<void()> hook);

  // Called when a status is built, to append daemon-specific "key=value key=value" text to
  // `out` (already cleared; reserve capacity once to keep it allocation-free).
  void set_detail(std::function<void(std::string& out)> fn);

  // STATE_RUNNING or STATE_DEGRADED (daemon_status_t constants); the runtime itself sets
  // STARTING before the loop and STOPPING in the final status.
  void set_state(std::int8_t state) noexcept { state_ = state; }
  // Records `message` as last_error (copied into a buffer reserved at construction; truncated
  // to 255 characters so that reporting never allocates).
  void report_error(std::string_view message) noexcept;

  // Runs the loop until a signal, request_stop() or the end of the replay, then shutdown().
  // The SIGINT/SIGTERM handlers are installed by a successful configure() and restored by the
  // destructor; they only set a flag that poll() turns into request_stop(). Returns 0 on an
  // orderly stop, 1 if the transport failed (live) or the replay input ended in a truncated or
  // corrupt event.
  [[nodiscard]] int run();
  // One loop iteration for tests and custom loops: live, waits up to `timeout_ms` for LCM
  // traffic; lockstep, dispatches one input event. Runs due timers. Returns false once stopped
  // or the replay has ended (does not run shutdown hooks: run() or shutdown() does).
  [[nodiscard]] bool poll(int timeout_ms);
  // Runs the shutdown hooks and publishes the final status (once; run() calls it).
  void shutdown();
  // Async-signal-safe and thread-safe.
  void request_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  [[nodiscard]] bool stop_requested() const noexcept {
    return stop_.load(std::memory_order_relaxed);
  }

  // Builds the current status message (also what the status timer publishes).
  [[nodiscard]] const sextant::daemon_status_t& status();
  void publish_status();

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] const RuntimeConfig& runtime_config() const noexcept { return rt_; }
  [[nodiscard]] bool lockstep() const noexcept { return !rt_.replay_in.empty(); }
  // [us] live: wall clock; lockstep: timestamp of the input event being processed.
  [[nodiscard]] std::int64_t now_utime() const noexcept;
  // Counters in creation order (the status channel is created by configure()); the status
  // message lists inputs first, then outputs.
  [[nodiscard]] const std::vector<ChannelCounters>& channels() const noexcept { return counters_; }
  [[nodiscard]] std::int64_t processed() const noexcept { return processed_; }
  // Heap allocations made while a handler ran (decode + handler), after the warm-up, by any
  // thread of the process: the dispatching thread and the helper threads a core runs for it
  // (publish allocations of the transport excluded). Also daemon_status_t's field.
  [[nodiscard]] std::int64_t steady_state_allocations() const noexcept {
    return steady_allocations_;
  }
  // Of those, the ones made by threads other than the dispatching one ("alloc_other_threads="
  // in the status detail once non-zero).
  [[nodiscard]] std::int64_t other_thread_allocations() const noexcept;
  // The live LCM instance (nullptr before configure() and in lockstep). Tests use it to inject
  // raw payloads on memq://.
  [[nodiscard]] lcm_t* lcm() noexcept;

  // Internal, used by Publisher: a buffer of at least `size` bytes for `channel`, and the
  // transmission of its first `size` bytes.
  [[nodiscard]] std::uint8_t* encode_buffer(std::size_t channel, std::size_t size);
  bool send(std::size_t channel, std::size_t size);
  void publish_failed(std::size_t channel) noexcept;

 private:
  struct Impl;
  void add_subscription(std::string_view channel, std::unique_ptr<detail::SubscriptionBase> sub);
  [[nodiscard]] std::size_t add_output(std::string_view channel);

  std::string name_;
  std::string description_;
  io::ParamTable& params_;
  RuntimeConfig rt_;
  std::atomic<bool> stop_{false};
  std::int8_t state_ = sextant::daemon_status_t::STATE_STARTING;
  std::vector<ChannelCounters> counters_;
  std::int64_t processed_ = 0;
  std::int64_t steady_allocations_ = 0;
  std::unique_ptr<Impl> impl_;
};

template <class Msg>
bool Publisher<Msg>::publish(const Msg& msg) {
  if (daemon_ == nullptr) return false;
  const int size = msg.getEncodedSize();
  if (size < 0) return false;
  std::uint8_t* buf = daemon_->encode_buffer(channel_, static_cast<std::size_t>(size));
  if (msg.encode(buf, 0, size) != size) {
    daemon_->publish_failed(channel_);
    return false;
  }
  return daemon_->send(channel_, static_cast<std::size_t>(size));
}

}  // namespace sextant::runtime
