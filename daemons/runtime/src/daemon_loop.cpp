// Daemon life cycle: configuration, the handleTimeout loop, signals, timers, shutdown.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <new>
#include <stdexcept>

#include "daemon_impl.hpp"

namespace sextant::runtime {
namespace {

// Set by the SIGINT/SIGTERM handler, which does nothing else (async-signal-safe: a lock-free
// atomic store). Process-wide because signals are; run() resets it when it starts.
std::atomic<bool> g_signal_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void on_stop_signal(int /*signo*/) {
  g_signal_stop.store(true, std::memory_order_relaxed);
}

// Longest single wait in handleTimeout: bounds how late a stop request from another thread
// (which cannot interrupt select()) is noticed.
constexpr int kMaxWaitMs = 100;
// Consecutive failing handleTimeout calls (not caused by a signal) before the live loop gives
// up: LCM reports a dead socket or the end of a file:// log this way.
constexpr int kMaxLcmErrors = 50;

// Allocation failure at start-up: a daemon sizes its buffers from the configuration after
// configure() (grids, particle sets, decode pools), so a size that passes validation but does
// not fit in memory throws std::bad_alloc (or std::length_error) out of main(), which ends in
// std::terminate. While a Daemon exists this handler turns that into a message naming the
// daemon and exit code 2, as for any other configuration error; every other reason to
// terminate goes to the previous handler. Process-wide because std::set_terminate is.
char g_terminate_name[64] = "daemon";
std::terminate_handler g_previous_terminate = nullptr;
// Set once the loop runs: from then on an allocation failure is a crash (systemd restarts it),
// not a configuration error (exit code 2, which the units do not restart).
std::atomic<bool> g_loop_running{false};

[[noreturn]] void on_terminate() {
  const char* what = nullptr;
  if (std::exception_ptr e = std::current_exception()) {
    try {
      std::rethrow_exception(e);
    } catch (const std::bad_alloc&) {
      what = "std::bad_alloc";
    } catch (const std::length_error&) {
      what = "std::length_error";
    } catch (...) {
    }
  }
  if (what != nullptr && !g_loop_running.load()) {
    std::fprintf(stderr,
                 "%s: out of memory at start-up (%s): the configured sizes need more memory than "
                 "this process can allocate; reduce them (see --help)\n",
                 g_terminate_name, what);
    std::fflush(stderr);
    std::_Exit(2);
  }
  if (g_previous_terminate != nullptr) g_previous_terminate();
  std::abort();
}

}  // namespace

std::int64_t wall_utime() noexcept {
  using namespace std::chrono;
  return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}
std::int64_t steady_us() noexcept {
  using namespace std::chrono;
  return duration_cast<microseconds>(steady_clock::now().time_since_epoch()).count();
}

Daemon::Daemon(std::string name, io::ParamTable& params)
    : name_(std::move(name)), params_(params), impl_(std::make_unique<Impl>(*this)) {
  params_.add("lcm_url",
              "LCM URL; \"\" = LCM default ($LCM_DEFAULT_URL, else "
              "udpm://239.255.76.67:7667?ttl=0); "
              "e.g. memq://, file:///path.lcm?speed=0",
              &rt_.lcm_url);
  params_.add_channel("status_channel", "channel of the daemon_status_t messages",
                      &rt_.status_channel);
  params_.add("status_period", "[s] period of the status messages (one more is sent at exit)",
              &rt_.status_period, 0.01, 3600.0);
  params_.add("replay_in", "lockstep replay: input LCM event log (\"\" = live mode on lcm_url)",
              &rt_.replay_in);
  params_.add("replay_out", "lockstep replay: output LCM event log (\"\" = discard outputs)",
              &rt_.replay_out);
  params_.add("replay_passthrough",
              "lockstep replay: also copy every input event to replay_out (for chaining daemons)",
              &rt_.replay_passthrough);
  params_.add("alloc_warmup",
              "messages per input channel before handler heap allocations count as steady-state",
              &rt_.alloc_warmup, 0, 1000000000);
  params_.add("queue_capacity", "LCM subscription queue bound [messages] (live mode)",
              &rt_.queue_capacity, 1, 100000);
  params_.add("time_jump_window",
              "[s] a stamp farther than this from its input's previous one is held until the "
              "next message confirms the jump or shows it was a single bad stamp (0 = off)",
              &rt_.time_jump_window, 0.0, 1e9);
  impl_->last_error.reserve(256);
  impl_->status.last_error.reserve(256);
  std::snprintf(g_terminate_name, sizeof g_terminate_name, "%s", name_.c_str());
  impl_->old_terminate = std::set_terminate(on_terminate);
  if (impl_->old_terminate != on_terminate) g_previous_terminate = impl_->old_terminate;
}

Daemon::~Daemon() {
  std::set_terminate(impl_->old_terminate);
  if (impl_->handlers_installed) {
    sigaction(SIGINT, &impl_->old_sigint, nullptr);
    sigaction(SIGTERM, &impl_->old_sigterm, nullptr);
  }
  // Subscriptions point into impl_; destroy the LCM instance (and its handlers) first.
  if (impl_->lcm != nullptr) lcm_destroy(impl_->lcm);
}

std::optional<int> Daemon::configure(int argc, const char* const* argv,
                                     const std::function<std::string()>& validate) {
  if (impl_->configured) {
    std::fprintf(stderr, "%s: configure() called twice\n", name_.c_str());
    return 2;
  }
  const io::CommandLine cl = io::parse_command_line(params_, argc, argv);
  if (cl.help) {
    std::printf(
        "Usage: %s [--config FILE] [--some-parameter=value | --some-parameter value ...]\n\n",
        name_.c_str());
    if (!description_.empty()) std::printf("%s\n\n", description_.c_str());
    std::printf(
        "Options:\n"
        "  --config FILE   read parameters from FILE ('key = value' lines, '#' comments);\n"
        "                  command-line values override the file\n"
        "  --print-config  print the effective configuration as a config file and exit\n"
        "  --help          this text\n\n"
        "Parameters (flags are kebab-case; a config file names them as in brackets):\n%s",
        params_.help().c_str());
    return 0;
  }
  if (!cl.error.empty()) {
    std::fprintf(stderr, "%s: %s\n", name_.c_str(), cl.error.c_str());
    return 2;
  }
  std::string err;
  if (!rt_.replay_out.empty() && rt_.replay_in.empty())
    err = "parameter 'replay_out' needs 'replay_in' (lockstep replay mode)";
  if (err.empty() && validate) {
    try {
      err = validate();
    } catch (const std::exception& e) {
      err = e.what();
    }
  }
  if (!err.empty()) {
    std::fprintf(stderr, "%s: invalid configuration: %s\n", name_.c_str(), err.c_str());
    return 2;
  }
  if (cl.print_config) {
    std::printf("%s", params_.config_text().c_str());
    return 0;
  }
  if (lockstep()) {
    err = impl_->open_replay();
  } else {
    impl_->lcm = lcm_create(rt_.lcm_url.empty() ? nullptr : rt_.lcm_url.c_str());
    if (impl_->lcm == nullptr)
      err = "parameter 'lcm_url': cannot create LCM for '" + rt_.lcm_url + "'";
    impl_->file_provider = rt_.lcm_url.rfind("file://", 0) == 0;
  }
  if (!err.empty()) {
    std::fprintf(stderr, "%s: %s\n", name_.c_str(), err.c_str());
    return 2;
  }
  if (impl_->lcm != nullptr)
    for (auto& in : impl_->inputs) impl_->subscribe_lcm(*in);
  impl_->status_output = add_output(rt_.status_channel);
  every(rt_.status_period, [this](std::int64_t) { publish_status(); });
  impl_->start_wall_utime = wall_utime();
  impl_->start_steady_us = steady_us();
  impl_->configured = true;

  // Handlers from here on (restored by the destructor), so that a SIGTERM that arrives before
  // run() is not fatal but simply makes run() stop at once. The line below is printed after
  // this point: whoever sees it knows the daemon can be stopped cleanly.
  g_signal_stop.store(false);
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a signal interrupts the select() inside handleTimeout
  impl_->handlers_installed = sigaction(SIGINT, &sa, &impl_->old_sigint) == 0 &&
                              sigaction(SIGTERM, &sa, &impl_->old_sigterm) == 0;
  std::fprintf(stderr, "effective config: %s\n", params_.effective_line().c_str());
  return std::nullopt;
}

void Daemon::every(double period_s, std::function<void(std::int64_t)> fn) {
  // NaN, <= 0 or absurd periods are programming errors (config ranges keep users out).
  if (!(period_s > 0.0 && period_s < 1e9))
    throw std::invalid_argument("Daemon::every: period_s must be in (0, 1e9)");
  Impl::Timer t;
  // At least 1 µs so that a timer always advances.
  t.period_us = std::max<std::int64_t>(1, static_cast<std::int64_t>(period_s * 1e6));
  t.fn = std::move(fn);
  impl_->timers.push_back(std::move(t));
}

void Daemon::on_shutdown(std::function<void()> hook) {
  impl_->shutdown_hooks.push_back(std::move(hook));
}

void Daemon::set_detail(std::function<void(std::string&)> fn) { impl_->detail_fn = std::move(fn); }

void Daemon::report_error(std::string_view message) noexcept {
  impl_->last_error.assign(message.substr(0, 255));
}

void Daemon::Impl::set_error(const char* fmt, ...) {
  char buf[256];
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf, sizeof(buf), fmt, ap);
  va_end(ap);
  if (n < 0) return;
  last_error.assign(buf, std::min<std::size_t>(static_cast<std::size_t>(n), sizeof(buf) - 1));
}

std::int64_t Daemon::now_utime() const noexcept {
  return lockstep() ? impl_->log_now : wall_utime();
}

std::int64_t Daemon::Impl::schedule_now() const {
  return daemon.lockstep() ? log_now : steady_us();
}

void Daemon::Impl::run_due_timers(std::int64_t now) {
  for (std::size_t i = 0; i < timers.size(); ++i) {
    Timer& t = timers[i];
    if (!t.armed) {
      t.next_due = now + t.period_us;
      t.armed = true;
      continue;
    }
    if (now < t.next_due) {
      // The clock went back by more than a period (lockstep: an event stamped far ahead, then
      // normal ones again): re-arm on the current time so the timer keeps running.
      if (TimeGuard::distance(t.next_due, now) > static_cast<std::uint64_t>(t.period_us))
        t.next_due = now + t.period_us;  // now < next_due <= INT64_MAX: no overflow
      continue;
    }
    // Fire once, then the next point of the period grid strictly after now (no burst of
    // catch-up calls after a stall or a gap in the log); saturated at the end of int64 time.
    const std::uint64_t late = TimeGuard::distance(now, t.next_due);
    const auto step = static_cast<std::int64_t>(static_cast<std::uint64_t>(t.period_us) -
                                                late % static_cast<std::uint64_t>(t.period_us));
    t.next_due = now > std::numeric_limits<std::int64_t>::max() - step
                     ? std::numeric_limits<std::int64_t>::max()
                     : now + step;
    try {
      timers[i].fn(daemon.now_utime());  // by index: fn may register new timers
    } catch (const std::exception& e) {
      set_error("timer failed: %s", e.what());
    } catch (...) {
      set_error("timer failed");
    }
  }
}

int Daemon::Impl::ms_until_next_timer(int limit_ms) const {
  const std::int64_t now = steady_us();
  std::int64_t wait_us = static_cast<std::int64_t>(limit_ms) * 1000;
  for (const Timer& t : timers)
    if (t.armed) wait_us = std::min(wait_us, std::max<std::int64_t>(0, t.next_due - now));
  return static_cast<int>((wait_us + 999) / 1000);
}

bool Daemon::poll(int timeout_ms) {
  if (!impl_->configured) return false;
  if (g_signal_stop.load(std::memory_order_relaxed)) request_stop();
  if (stop_requested()) return false;
  if (!impl_->loop_started) {
    impl_->loop_started = true;
    g_loop_running.store(true, std::memory_order_relaxed);
    if (state_ == sextant::daemon_status_t::STATE_STARTING)
      state_ = sextant::daemon_status_t::STATE_RUNNING;
  }
  if (lockstep()) return impl_->replay_step() && !stop_requested();

  impl_->service.ready();
  impl_->service.tick(steady_us());
  impl_->run_due_timers(impl_->schedule_now());
  const int wait = impl_->ms_until_next_timer(std::clamp(timeout_ms, 0, kMaxWaitMs));
  errno = 0;
  const int r = lcm_handle_timeout(impl_->lcm, wait);
  if (r < 0 && errno != EINTR && !g_signal_stop.load(std::memory_order_relaxed)) {
    if (impl_->file_provider) {
      // LCM's file:// provider reports the end of its log as a handle error: an orderly end.
      impl_->exit_message = "end of the file:// log";
      return false;
    }
    if (++impl_->consecutive_lcm_errors >= kMaxLcmErrors) {
      impl_->set_error("LCM transport failed (handleTimeout returned %d)", r);
      impl_->exit_message = impl_->last_error;
      impl_->transport_failed = true;
      return false;
    }
  } else {
    impl_->consecutive_lcm_errors = 0;
  }
  impl_->run_due_timers(impl_->schedule_now());
  if (g_signal_stop.load(std::memory_order_relaxed)) request_stop();
  return !stop_requested();
}

int Daemon::run() {
  if (!impl_->configured) {
    std::fprintf(stderr, "%s: run() before a successful configure()\n", name_.c_str());
    return 2;
  }
  while (poll(kMaxWaitMs)) {
  }
  shutdown();
  if (!impl_->exit_message.empty())
    std::fprintf(stderr, "%s: %s\n", name_.c_str(), impl_->exit_message.c_str());
  return impl_->transport_failed || impl_->replay_truncated ? 1 : 0;
}

void Daemon::shutdown() {
  if (impl_->shut_down || !impl_->configured) return;
  impl_->shut_down = true;
  if (!lockstep()) impl_->service.stopping();  // before the final save, which may take a while
  // A message still held back by its TimeGuard was a jump nothing confirmed.
  for (const auto& in : impl_->inputs)
    if (in->guard.holding()) ++counters_[in->counter].dropped;
  for (auto& hook : impl_->shutdown_hooks) {
    try {
      hook();
    } catch (const std::exception& e) {
      impl_->set_error("shutdown hook failed: %s", e.what());
    } catch (...) {
      impl_->set_error("shutdown hook failed");
    }
  }
  state_ = sextant::daemon_status_t::STATE_STOPPING;
  publish_status();
  if (lockstep()) impl_->close_replay();
}

}  // namespace sextant::runtime
