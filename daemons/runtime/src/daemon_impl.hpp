#pragma once
// Private state of sextant::runtime::Daemon, shared by the .cpp files of the runtime
// (daemon_loop, channels, status, lockstep_replay). Not installed, not included by users.
#include <lcm/lcm.h>
#include <signal.h>

#include <cstdint>
#include <exception>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <string>
#include <vector>

#include "service_notify.hpp"
#include "sextant/io/lcm_log_reader.hpp"
#include "sextant/runtime/daemon.hpp"
#include "sextant/runtime/latency_window.hpp"
#include "stamp_gaps.hpp"

namespace sextant::runtime {

struct Daemon::Impl {
  explicit Impl(Daemon& d) : daemon(d) {}

  struct Input {
    Impl* impl = nullptr;
    std::string channel;
    std::size_t counter = 0;  // index into Daemon::counters_
    std::unique_ptr<detail::SubscriptionBase> sub;
    lcm_subscription_t* lcm_sub = nullptr;
    std::int64_t seen = 0;  // payloads dispatched (for the allocation warm-up)
    TimeGuard guard;
    std::vector<std::uint8_t> held;  // payload held back by `guard` (TimeGuard::kHold)
    std::int64_t held_recv_utime = 0;
    // queue_admission.cpp: wall-clock start times [us] of the last queue_capacity + 1 admitted
    // payloads (a ring; `started` counts them all), and the stamp-gap count of every arrival.
    std::vector<std::int64_t> start_ring;
    std::int64_t started = 0;
    StampGaps gaps;
  };
  struct Output {
    std::string channel;
    std::size_t counter = 0;
    std::vector<std::uint8_t> buffer;  // reused encode buffer; grows to the largest message
    lcm::LogEvent event{};             // reused lockstep event (channel set once: no allocation)
  };
  struct Timer {
    std::int64_t period_us = 0;
    std::int64_t next_due = 0;  // on the scheduling clock (steady µs live, log µs lockstep)
    bool armed = false;         // next_due set relative to the loop start
    std::function<void(std::int64_t)> fn;
  };

  // --- channels.cpp ---
  // Decodes and handles one payload for one subscription; counts everything; never throws.
  void dispatch(Input& in, const void* data, int size, std::int64_t recv_utime);
  // Counts the result of one handled (or undecodable) message.
  void account(Input& in, detail::SubscriptionBase::Result result, std::int64_t recv_utime,
               int size);
  // TimeGuard bookkeeping of a decoded message; returns the result to account, or false when
  // the message was held back.
  bool handle_guarded(Input& in, const void* data, int size, std::int64_t recv_utime,
                      detail::SubscriptionBase::Result& result);
  void run_time_jump_hooks(Input& in);
  void subscribe_lcm(Input& in);
  static void on_lcm_message(const lcm_recv_buf_t* rbuf, const char* channel, void* user);

  // --- queue_admission.cpp ---
  // Widens LCM's queue for `in` and sizes its admission ring (after lcm_subscribe).
  void init_admission(Input& in);
  // The daemon's own bounded-queue decision for one arriving payload; false = discarded and
  // counted as queue_lost. Also counts stamp gaps.
  [[nodiscard]] bool admit(Input& in, const lcm_recv_buf_t& rbuf);

  // --- daemon_loop.cpp ---
  [[nodiscard]] std::int64_t schedule_now() const;  // [us] clock the timers run on
  void run_due_timers(std::int64_t now);
  [[nodiscard]] int ms_until_next_timer(int limit_ms) const;
  void set_error(const char* fmt, ...) __attribute__((format(printf, 2, 3)));

  // --- lockstep_replay.cpp ---
  [[nodiscard]] std::string open_replay();  // "" or an error naming the parameter and file
  [[nodiscard]] bool replay_step();         // dispatches one event; false at the end
  void read_next_event();                   // into `pending`; reports and skips corrupt events
  bool write_replay(Output& out, std::size_t size);
  void close_replay();

  Daemon& daemon;
  bool configured = false;
  bool loop_started = false;
  bool shut_down = false;
  bool transport_failed = false;
  bool file_provider = false;  // lcm_url is file://: a handle error means end of log
  std::string exit_message;    // printed by run() when the loop ended for a reason
  bool handlers_installed = false;
  struct sigaction old_sigint {};
  struct sigaction old_sigterm {};
  std::terminate_handler old_terminate = nullptr;  // restored by the destructor
  int consecutive_lcm_errors = 0;
  ServiceNotifier service;  // systemd READY/WATCHDOG/STOPPING (live mode only)

  lcm_t* lcm = nullptr;
  std::vector<std::unique_ptr<Input>> inputs;  // stable addresses: LCM holds Input* as userdata
  std::vector<Output> outputs;                 // index = Publisher channel index
  std::vector<Timer> timers;
  std::vector<std::function<void()>> shutdown_hooks;
  std::vector<std::function<void(const TimeJump&)>> time_jump_hooks;
  std::int64_t time_jumps = 0;  // over all inputs
  std::function<void(std::string&)> detail_fn;
  std::size_t status_output = 0;

  LatencyWindow latency{1024};
  std::string last_error;     // reserved at construction: report_error() never allocates
  std::string handler_error;  // message of a handler exception, moved into last_error
  std::uint64_t transport_allocations = 0;  // made inside lcm_publish / log writes (excluded)
  // Of the steady-state allocations, those made by threads other than the dispatching one.
  std::uint64_t other_thread_allocations = 0;
  sextant::daemon_status_t status;
  std::int64_t start_wall_utime = 0;
  std::int64_t start_steady_us = 0;

  // Lockstep replay.
  sextant::io::LcmLogReader replay_in;
  std::unique_ptr<lcm::LogFile> replay_out;
  sextant::io::LcmLogEvent pending;  // next input event (buffers reused for every event)
  bool has_pending = false;
  bool replay_truncated = false;  // the input held a truncated or corrupt event
  std::int64_t log_now = 0;       // [us] timestamp of the event being processed
  std::int64_t log_start = 0;     // [us] timestamp of the first event
  std::int64_t out_events = 0;
  lcm::LogEvent passthrough{};  // reused for replay_passthrough copies
};

// Wall-clock and steady-clock time in µs.
[[nodiscard]] std::int64_t wall_utime() noexcept;
[[nodiscard]] std::int64_t steady_us() noexcept;

}  // namespace sextant::runtime
