#pragma once
// A fixed pool of threads started once; run() executes one job on all of them (the calling
// thread included, as worker 0) and returns when all are done. No allocation per run().
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace sextant::octree_mapping {

class WorkerPool {
 public:
  using Job = void (*)(void* context, int worker, int workers);
  // threads >= 1; threads - 1 helper threads are started here.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void run(Job job, void* context);
  [[nodiscard]] int size() const noexcept { return threads_; }

 private:
  void loop(int worker);
  int threads_;
  std::vector<std::thread> helpers_;
  std::mutex mutex_;
  std::condition_variable start_cv_;
  std::condition_variable done_cv_;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  Job job_ = nullptr;
  void* context_ = nullptr;
};

}  // namespace sextant::octree_mapping
