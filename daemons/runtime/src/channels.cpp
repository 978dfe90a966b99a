// Subscriptions and publishers: counting, allocation accounting, latency, transport calls.
#include <sextant/allocation_counter/allocation_counter.hpp>

#include "daemon_impl.hpp"

namespace sextant::runtime {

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
  const Event event{in.channel, recv_utime, static_cast<std::size_t>(size)};

  const std::uint64_t alloc0 = sextant::thread_allocation_count();
  const std::uint64_t transport0 = transport_allocations;
  const auto result = in.sub->dispatch(data, size, event, handler_error);
  const std::uint64_t made = sextant::thread_allocation_count() - alloc0;
  const std::uint64_t by_transport = transport_allocations - transport0;
  if (in.seen >= daemon.rt_.alloc_warmup && made > by_transport)
    daemon.steady_allocations_ += static_cast<std::int64_t>(made - by_transport);
  ++in.seen;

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

std::size_t Daemon::add_output(std::string_view channel) {
  for (std::size_t i = 0; i < impl_->outputs.size(); ++i)
    if (impl_->outputs[i].channel == channel) return i;
  Impl::Output out;
  out.channel = std::string(channel);
  out.counter = counters_.size();
  out.event.channel = out.channel;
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
  const std::uint64_t alloc0 = sextant::thread_allocation_count();
  bool ok = false;
  if (lockstep()) {
    ok = impl_->write_replay(out, size);
  } else if (impl_->lcm != nullptr) {
    ok = lcm_publish(impl_->lcm, out.channel.c_str(), out.buffer.data(),
                     static_cast<unsigned int>(size)) == 0;
  }
  impl_->transport_allocations += sextant::thread_allocation_count() - alloc0;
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
