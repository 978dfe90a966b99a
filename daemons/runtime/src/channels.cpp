// Subscriptions and publishers: counting, allocation accounting, latency, transport calls.
#include <sextant/allocation_counter/allocation_counter.hpp>

#include "daemon_impl.hpp"

namespace sextant::runtime {

namespace {
constexpr std::size_t kInitialEncodeBufferBytes = 8192;  // [bytes] per output channel
}  // namespace

void Daemon::add_subscription(std::string_view channel,
                              std::unique_ptr<detail::SubscriptionBase> sub) {
  auto in = std::make_unique<Impl::Input>();
  in->impl = impl_.get();
  in->channel = std::string(channel);
  in->counter = counters_.size();
  in->sub = std::move(sub);
  ChannelCounters c;
  c.channel = in->channel;
  c.subscribed = true;
  counters_.push_back(std::move(c));
  impl_->inputs.push_back(std::move(in));
  if (impl_->lcm != nullptr) impl_->subscribe_lcm(*impl_->inputs.back());
}

void Daemon::Impl::subscribe_lcm(Input& in) {
  // The C API directly: the C++ wrapper would build a std::string of the channel name for
  // every message (an allocation for names over 15 characters).
  in.lcm_sub = lcm_subscribe(lcm, in.channel.c_str(), &Impl::on_lcm_message, &in);
  if (in.lcm_sub != nullptr)
    lcm_subscription_set_queue_capacity(in.lcm_sub, daemon.rt_.queue_capacity);
  init_admission(in);
}

void Daemon::Impl::on_lcm_message(const lcm_recv_buf_t* rbuf, const char* /*channel*/, void* user) {
  auto* in = static_cast<Input*>(user);
  if (!in->impl->admit(*in, *rbuf)) return;
  in->impl->dispatch(*in, rbuf->data, static_cast<int>(rbuf->data_size), rbuf->recv_utime);
}

void Daemon::Impl::dispatch(Input& in, const void* data, int size, std::int64_t recv_utime) {
  {
    ChannelCounters& c = daemon.counters_[in.counter];
    ++c.messages;
    c.bytes += size;
  }
  // Process-wide: a core's helper threads (the grid's insertion workers, the octree's ray-key
  // workers) allocate on the handler's behalf, and the handler waits for them. The calling
  // thread's own count is kept beside it to report what the other threads made.
  const std::uint64_t alloc0 = sextant::process_allocation_count();
  const std::uint64_t own0 = sextant::thread_allocation_count();
  const std::uint64_t transport0 = transport_allocations;
  std::uint64_t held_copies = 0;  // allocations of the held-back copy (rare, not the handler's)
  auto result = detail::SubscriptionBase::Result::kDecodeError;
  bool handled = true;
  if (in.sub->decode(data, size)) {
    const std::uint64_t before = sextant::thread_allocation_count();
    handled = handle_guarded(in, data, size, recv_utime, result);
    if (!handled) held_copies = sextant::thread_allocation_count() - before;
  }
  const std::uint64_t made = sextant::process_allocation_count() - alloc0 - held_copies;
  const std::uint64_t own = sextant::thread_allocation_count() - own0 - held_copies;
  const std::uint64_t by_transport = transport_allocations - transport0;
  if (in.seen >= daemon.rt_.alloc_warmup && made > by_transport) {
    daemon.steady_allocations_ += static_cast<std::int64_t>(made - by_transport);
    // What the calling thread made beyond the transport's is its own; the rest, other threads'.
    const std::uint64_t own_net = own > by_transport ? own - by_transport : 0;
    if (made - by_transport > own_net) other_thread_allocations += made - by_transport - own_net;
  }
  ++in.seen;
  if (handled) account(in, result, recv_utime, size);
}

bool Daemon::Impl::handle_guarded(Input& in, const void* data, int size, std::int64_t recv_utime,
                                  detail::SubscriptionBase::Result& result) {
  const Event event{in.channel, recv_utime, static_cast<std::size_t>(size)};
  std::int64_t stamp = 0;
  const double window_s = daemon.rt_.time_jump_window;
  if (window_s <= 0.0 || !in.sub->stamp(stamp)) {
    result = in.sub->handle(event, handler_error);
    return true;
  }
  const auto window_us = static_cast<std::int64_t>(window_s * 1e6);
  const std::int64_t base = in.guard.base();
  const bool was_holding = in.guard.holding();
  switch (in.guard.admit(stamp, recv_utime, window_us)) {
    case TimeGuard::Verdict::kPass:
      result = in.sub->handle(event, handler_error);
      return true;
    case TimeGuard::Verdict::kHold: {
      ChannelCounters& c = daemon.counters_[in.counter];
      if (was_holding) ++c.dropped;  // the jump it replaces was never confirmed
      ++c.time_jumps;
      ++time_jumps;
      in.held.assign(static_cast<const std::uint8_t*>(data),
                     static_cast<const std::uint8_t*>(data) + size);
      in.held_recv_utime = recv_utime;
      set_error(
          "%s: stamp %lld us is %.6g s from the input's time %lld us (time_jump_window %g s): "
          "held until the next message",
          in.channel.c_str(), static_cast<long long>(stamp),
          static_cast<double>(stamp) * 1e-6 - static_cast<double>(base) * 1e-6,
          static_cast<long long>(base), window_s);
      return false;
    }
    case TimeGuard::Verdict::kOutlier: {
      ++daemon.counters_[in.counter].dropped;
      set_error("%s: stamp %lld us was a single jump: discarded", in.channel.c_str(),
                static_cast<long long>(in.guard.held_utime()));
      result = in.sub->handle(event, handler_error);
      return true;
    }
    case TimeGuard::Verdict::kConfirmed: {
      run_time_jump_hooks(in);
      set_error(
          "%s: time jump from %lld us to %lld us confirmed by the next message: input time "
          "base reset",
          in.channel.c_str(), static_cast<long long>(in.guard.previous_base()),
          static_cast<long long>(in.guard.held_utime()));
      // The held message first (it came first), then this one: decoded again, in order.
      const Event held_event{in.channel, in.held_recv_utime, in.held.size()};
      const auto held_result = in.sub->decode(in.held.data(), static_cast<int>(in.held.size()))
                                   ? in.sub->handle(held_event, handler_error)
                                   : detail::SubscriptionBase::Result::kDecodeError;
      account(in, held_result, in.held_recv_utime, static_cast<int>(in.held.size()));
      result = in.sub->decode(data, size) ? in.sub->handle(event, handler_error)
                                          : detail::SubscriptionBase::Result::kDecodeError;
      return true;
    }
  }
  return true;
}

void Daemon::Impl::run_time_jump_hooks(Input& in) {
  const TimeJump jump{in.channel, in.guard.previous_base(), in.guard.held_utime()};
  for (auto& hook : time_jump_hooks) {
    try {
      hook(jump);
    } catch (const std::exception& e) {
      set_error("time jump hook failed: %s", e.what());
    } catch (...) {
      set_error("time jump hook failed");
    }
  }
}

void Daemon::Impl::account(Input& in, detail::SubscriptionBase::Result result,
                           std::int64_t recv_utime, int size) {
  // Looked up again: a handler may have added channels (and moved the counters).
  ChannelCounters& c = daemon.counters_[in.counter];
  switch (result) {
    case detail::SubscriptionBase::Result::kProcessed:
      ++daemon.processed_;
      // Receipt (LCM's receive timestamp, wall clock) to end of processing. Lockstep records
      // nothing: its status must not depend on the wall clock.
      if (!daemon.lockstep()) latency.add(static_cast<double>(wall_utime() - recv_utime));
      break;
    case detail::SubscriptionBase::Result::kDropped:
      ++c.dropped;
      if (!handler_error.empty()) {
        set_error("%s: handler failed: %s", in.channel.c_str(), handler_error.c_str());
        handler_error.clear();
      }
      break;
    case detail::SubscriptionBase::Result::kDecodeError:
      ++c.dropped;
      ++c.decode_errors;
      set_error("%s: payload of %d bytes does not decode (truncated, garbled or wrong type)",
                in.channel.c_str(), size);
      break;
  }
}

void Daemon::on_time_jump(std::function<void(const TimeJump&)> hook) {
  impl_->time_jump_hooks.push_back(std::move(hook));
}

std::size_t Daemon::add_output(std::string_view channel) {
  for (std::size_t i = 0; i < impl_->outputs.size(); ++i)
    if (impl_->outputs[i].channel == channel) return i;
  Impl::Output out;
  out.channel = std::string(channel);
  out.counter = counters_.size();
  out.event.channel = out.channel;
  // Sized at start for the messages a daemon publishes per input (poses, odometry, detections:
  // 100-300 bytes; a 1100-beam scan 4.4 kB): the first one, which comes after the allocation
  // warm-up when a daemon starts publishing late (the localizer at start_utime), must not grow
  // it. Larger messages (map tiles, particle sets) grow it once, on their first publish.
  out.buffer.resize(kInitialEncodeBufferBytes);
  ChannelCounters c;
  c.channel = out.channel;
  c.subscribed = false;
  counters_.push_back(std::move(c));
  impl_->outputs.push_back(std::move(out));
  return impl_->outputs.size() - 1;
}

std::uint8_t* Daemon::encode_buffer(std::size_t channel, std::size_t size) {
  auto& buf = impl_->outputs[channel].buffer;
  // Grow only: a smaller message reuses the buffer, so steady state never allocates. At least
  // one byte so that data() is never null.
  if (buf.size() < size || buf.empty()) buf.resize(size > 0 ? size : 1);
  return buf.data();
}

bool Daemon::send(std::size_t channel, std::size_t size) {
  Impl::Output& out = impl_->outputs[channel];
  ChannelCounters& c = counters_[out.counter];
  const std::uint64_t alloc0 = sextant::process_allocation_count();
  bool ok = false;
  if (lockstep()) {
    ok = impl_->write_replay(out, size);
  } else if (impl_->lcm != nullptr) {
    ok = lcm_publish(impl_->lcm, out.channel.c_str(), out.buffer.data(),
                     static_cast<unsigned int>(size)) == 0;
  }
  impl_->transport_allocations += sextant::process_allocation_count() - alloc0;
  if (ok) {
    ++c.messages;
    c.bytes += static_cast<std::int64_t>(size);
  } else {
    ++c.dropped;
    impl_->set_error("%s: publish of %zu bytes failed", out.channel.c_str(), size);
  }
  return ok;
}

void Daemon::publish_failed(std::size_t channel) noexcept {
  Impl::Output& out = impl_->outputs[channel];
  ++counters_[out.counter].dropped;
  impl_->set_error("%s: message does not encode (array longer than its count field?)",
                   out.channel.c_str());
}

lcm_t* Daemon::lcm() noexcept { return impl_->lcm; }

}  // namespace sextant::runtime
