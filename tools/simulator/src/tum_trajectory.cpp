#include "sextant/sim/tum_trajectory.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>

#include "sextant/io/atomic_file.hpp"

namespace sextant::sim {

std::string format_tum(const std::vector<TruthSample>& samples) {
  std::string out;
  out.reserve(samples.size() * 96);
  char line[256];
  for (const TruthSample& s : samples) {
    // Integer seconds and microseconds printed apart: exact, no floating rounding of utime.
    const std::int64_t sec = s.utime / 1000000, usec = s.utime % 1000000;
    const int n =
        std::snprintf(line, sizeof line, "%" PRId64 ".%06" PRId64 " %.9f %.9f 0 0 0 %.12f %.12f\n",
                      sec, usec < 0 ? -usec : usec, s.pose.x(), s.pose.y(),
                      std::sin(s.pose.z() / 2.0), std::cos(s.pose.z() / 2.0));
    out.append(line, static_cast<std::size_t>(n));
  }
  return out;
}

std::string write_tum(const std::filesystem::path& path, const std::vector<TruthSample>& samples) {
  return map_io::write_file_atomically(path, format_tum(samples));
}

}  // namespace sextant::sim
