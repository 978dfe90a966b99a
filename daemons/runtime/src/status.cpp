// The daemon_status_t message: built from the counters in place, so that publishing it
// reuses the same strings and vectors every time.
#include <unistd.h>

#include <cstdio>

#include "daemon_impl.hpp"

namespace sextant::runtime {

const sextant::daemon_status_t& Daemon::status() {
  sextant::daemon_status_t& s = impl_->status;
  const bool replay = lockstep();
  if (replay) {
    // Nothing that depends on the wall clock or the process: byte-identical replays.
    s.utime = impl_->log_now;
    s.pid = 0;
    // In double: a hostile log's timestamps may be any int64 values.
    s.uptime = (static_cast<double>(impl_->log_now) - static_cast<double>(impl_->log_start)) * 1e-6;
  } else {
    s.utime = wall_utime();
    s.pid = static_cast<std::int32_t>(getpid());
    s.uptime = static_cast<double>(steady_us() - impl_->start_steady_us) * 1e-6;
  }
  s.name = name_;
  s.state = state_;
  s.nchannels = static_cast<std::int32_t>(counters_.size());
  if (s.channels.size() != counters_.size()) s.channels.resize(counters_.size());
  // Inputs first, then outputs, each in creation order.
  std::size_t k = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (const ChannelCounters& c : counters_) {
      if (c.subscribed != (pass == 0)) continue;
      sextant::channel_stats_t& out = s.channels[k++];
      out.channel = c.channel;
      out.subscribed = c.subscribed;
      out.messages = c.messages;
      out.dropped = c.dropped;
      out.decode_errors = c.decode_errors;
      out.bytes = c.bytes;
      out.queue_lost = c.queue_lost;
      out.stamp_gaps = c.stamp_gaps;
    }
  }
  s.processed = processed_;
  if (replay) {
    s.latency_p50 = s.latency_p99 = s.latency_max = 0.0;
  } else {
    const LatencyWindow::Summary lat = impl_->latency.summary();
    s.latency_p50 = lat.p50;
    s.latency_p99 = lat.p99;
    s.latency_max = lat.max;
  }
  s.steady_state_allocations = steady_allocations_;
  s.last_error = impl_->last_error;
  s.detail.clear();
  if (impl_->detail_fn) {
    try {
      impl_->detail_fn(s.detail);
    } catch (...) {
      s.detail.clear();
    }
  }
  if (impl_->other_thread_allocations > 0) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%salloc_other_threads=%llu", s.detail.empty() ? "" : " ",
                  static_cast<unsigned long long>(impl_->other_thread_allocations));
    s.detail += buf;
  }
  if (impl_->time_jumps > 0) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%stime_jumps=%lld", s.detail.empty() ? "" : " ",
                  static_cast<long long>(impl_->time_jumps));
    s.detail += buf;
  }
  return s;
}

std::int64_t Daemon::other_thread_allocations() const noexcept {
  return static_cast<std::int64_t>(impl_->other_thread_allocations);
}

void Daemon::publish_status() {
  if (!impl_->configured) return;
  // Counters first (the status channel counts its own publications from the next one on).
  const sextant::daemon_status_t& s = status();
  Publisher<sextant::daemon_status_t>(this, impl_->status_output).publish(s);
}

}  // namespace sextant::runtime
