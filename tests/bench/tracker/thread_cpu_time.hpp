#pragma once
// CPU time of the calling thread [s]: the ratio benchmarks compare implementations by the CPU
// time they use on one core, which a shared, loaded machine does not distort the way wall time is.
#include <time.h>

namespace tracker_bench {

inline double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace tracker_bench
