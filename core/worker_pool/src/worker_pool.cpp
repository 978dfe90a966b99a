#include "sextant/worker_pool/worker_pool.hpp"

namespace sextant {
namespace {

inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Spins until pred() holds or kSpin has passed; true if it holds. The clock is read every 64
// pauses only (a pause is tens of cycles, a clock read about as much).
template <class Pred>
bool spin_until(Pred pred) noexcept {
  const auto deadline = std::chrono::steady_clock::now() + WorkerPool::kSpin;
  while (true) {
    for (int k = 0; k < 64; ++k) {
      if (pred()) return true;
      cpu_relax();
    }
    if (std::chrono::steady_clock::now() > deadline) return pred();
  }
}

}  // namespace

WorkerPool::WorkerPool(int threads) : threads_(threads < 1 ? 1 : threads) {
  helpers_.reserve(static_cast<std::size_t>(threads_ - 1));
  for (int w = 1; w < threads_; ++w) helpers_.emplace_back([this, w] { loop(w); });
}

WorkerPool::~WorkerPool() {
  stop_ = true;  // published by the release increment below
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (std::thread& t : helpers_) t.join();
}

void WorkerPool::run(Job job, void* context) {
  if (threads_ == 1) {
    job(context, 0, 1);
    return;
  }
  job_ = job;
  context_ = context;
  pending_.store(threads_ - 1, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  job(context, 0, threads_);
  if (spin_until([this] { return pending_.load(std::memory_order_acquire) == 0; })) return;
  for (int p = pending_.load(std::memory_order_acquire); p != 0;
       p = pending_.load(std::memory_order_acquire))
    pending_.wait(p, std::memory_order_acquire);
}

void WorkerPool::loop(int worker) {
  std::uint32_t seen = 0;
  while (true) {
    if (!spin_until([&] { return generation_.load(std::memory_order_acquire) != seen; })) {
      for (std::uint32_t g = seen; g == seen; g = generation_.load(std::memory_order_acquire))
        generation_.wait(g, std::memory_order_acquire);
    }
    seen = generation_.load(std::memory_order_acquire);
    if (stop_) return;
    job_(context_, worker, threads_);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
  }
}

}  // namespace sextant
