// The bounded subscription queue (live mode), with every discarded payload counted.
//
// LCM 1.3 (lcm/lcm.c) bounds a queue by a counter, not by message: lcm_try_enqueue_message()
// admits an arriving message to a subscription while its num_queued_messages <= capacity, the
// provider (lcm_udpm.c) discards a message no subscription admitted without telling anyone, and
// lcm_dispatch_handlers() calls, for each queued message in arrival order, every subscription
// whose num_queued_messages > 0 (decrementing it first). Nothing of this is visible through
// the API, so the runtime gives LCM a wide queue, kWideFactor x queue_capacity (at least
// kWideMin), and takes LCM's decision itself, per payload, at dispatch: a payload that arrived
// (rbuf.recv_utime, LCM's receive time on the wall clock) while queue_capacity + 1 admitted
// payloads were still waiting (their handlers had not started) is discarded and counted as
// queue_lost; the others are dispatched. That is LCM's rule, replayed with the known start
// times; a discarded payload costs one comparison, so the backlog drains at once and the
// handler gets the same, fresh messages LCM's own bound would give it. (A second, counting-only
// subscription beside LCM's bounded one would count the loss too, but LCM then keeps the wide
// backlog and hands the bounded subscription its oldest messages, seconds stale under load.)
//
// What queue_lost cannot see: payloads LCM discarded because even the wide queue was full, and
// everything lost before LCM (the kernel's socket buffer, the network, the sender). For inputs
// whose type starts with an int64 utime the stamp-gap count (stamp_gaps.hpp) sees those on
// periodic streams, from every payload that reached the process. The runtime takes the queue
// decision only for udpm (LCM's multicast provider, which receives on its own thread); other
// providers keep LCM's own bound and count no queue_lost (memq:// admits each message as it
// dispatches it), and so does a udpm payload whose receive time is not on the wall clock.
// Lockstep has no queue.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "daemon_impl.hpp"

namespace sextant::runtime {
namespace {

constexpr int kWideFactor = 10;
constexpr int kWideMin = 300;
// A receive time further than this from the wall clock is not a wall-clock time.
constexpr std::int64_t kClockAhead = 1'000'000;     // [us]
constexpr std::int64_t kClockBehind = 600'000'000;  // [us]

std::int64_t be64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = v << 8 | p[i];
  return static_cast<std::int64_t>(v);
}

}  // namespace

void Daemon::Impl::init_admission(Input& in) {
  // The provider: the URL, else $LCM_DEFAULT_URL, else LCM's default (udpm).
  const char* env = std::getenv("LCM_DEFAULT_URL");
  const std::string_view url = !daemon.rt_.lcm_url.empty() ? std::string_view(daemon.rt_.lcm_url)
                               : env != nullptr && *env != '\0' ? std::string_view(env)
                                                                : std::string_view("udpm://");
  in.start_ring.clear();
  in.started = 0;
  if (url.substr(0, 4) != "udpm") return;  // no receive queue: every payload is dispatched
  const int capacity = daemon.rt_.queue_capacity;
  if (in.lcm_sub != nullptr)
    lcm_subscription_set_queue_capacity(in.lcm_sub, std::max(kWideMin, kWideFactor * capacity));
  in.start_ring.assign(static_cast<std::size_t>(capacity) + 1, 0);
}

bool Daemon::Impl::admit(Input& in, const lcm_recv_buf_t& rbuf) {
  ChannelCounters& c = daemon.counters_[in.counter];
  // Past the 8-byte fingerprint; a payload too short to hold a stamp is the decoder's business.
  if (in.sub->leading_utime() && rbuf.data_size >= 16) {
    in.gaps.add(be64(static_cast<const std::uint8_t*>(rbuf.data) + 8));
    c.stamp_gaps = in.gaps.gaps();
  }
  if (in.start_ring.empty()) return true;
  const std::int64_t now = wall_utime();
  const std::int64_t arrival = rbuf.recv_utime;
  if (arrival > now + kClockAhead || arrival < now - kClockBehind) return true;
  // Admitted payloads still waiting when this one arrived: the newest ones whose handler
  // started after `arrival` (start times increase along the ring).
  const auto k = static_cast<std::int64_t>(in.start_ring.size());
  std::int64_t waiting = 0;
  while (waiting < k && waiting < in.started &&
         in.start_ring[static_cast<std::size_t>((in.started - 1 - waiting) % k)] > arrival)
    ++waiting;
  if (waiting == k) {  // LCM admits while num_queued_messages <= capacity, i.e. < capacity + 1
    ++c.queue_lost;
    return false;
  }
  in.start_ring[static_cast<std::size_t>(in.started % k)] = now;
  ++in.started;
  return true;
}

}  // namespace sextant::runtime
