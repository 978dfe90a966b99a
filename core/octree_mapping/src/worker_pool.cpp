#include "sextant/octree_mapping/worker_pool.hpp"

namespace sextant::octree_mapping {

WorkerPool::WorkerPool(int threads) : threads_(threads < 1 ? 1 : threads) {
  helpers_.reserve(static_cast<std::size_t>(threads_ - 1));
  for (int w = 1; w < threads_; ++w) helpers_.emplace_back([this, w] { loop(w); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (std::thread& t : helpers_) t.join();
}

void WorkerPool::run(Job job, void* context) {
  if (threads_ == 1) {
    job(context, 0, 1);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = job;
    context_ = context;
    pending_ = threads_ - 1;
    ++generation_;
  }
  start_cv_.notify_all();
  job(context, 0, threads_);
  std::unique_lock<std::mutex> lock(mutex_);
  done_cv_.wait(lock, [this] { return pending_ == 0; });
}

void WorkerPool::loop(int worker) {
  std::uint64_t seen = 0;
  while (true) {
    Job job;
    void* context;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
      context = context_;
    }
    job(context, worker, threads_);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --pending_;
    }
    done_cv_.notify_one();
  }
}

}  // namespace sextant::octree_mapping
