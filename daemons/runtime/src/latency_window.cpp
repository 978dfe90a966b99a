#include "sextant/runtime/latency_window.hpp"

#include <algorithm>
#include <cmath>

namespace sextant::runtime {

LatencyWindow::LatencyWindow(std::size_t capacity)
    : ring_(std::max<std::size_t>(capacity, 1), 0.0), scratch_(ring_.size(), 0.0) {}

void LatencyWindow::add(double latency_us) noexcept {
  const double v = (latency_us > 0.0 && std::isfinite(latency_us)) ? latency_us : 0.0;
  ring_[next_] = v;
  next_ = (next_ + 1) % ring_.size();
  count_ = std::min(count_ + 1, ring_.size());
  max_ = std::max(max_, v);
}

LatencyWindow::Summary LatencyWindow::summary() noexcept {
  Summary s;
  s.max = max_;
  if (count_ == 0) return s;
  // The window holds the last count_ samples; their order does not matter for percentiles.
  std::copy(ring_.begin(), ring_.begin() + static_cast<std::ptrdiff_t>(count_), scratch_.begin());
  const auto first = scratch_.begin();
  const auto last = scratch_.begin() + static_cast<std::ptrdiff_t>(count_);
  // Nearest rank: the k-th smallest with k = ceil(p * n) (1-based), via nth_element (O(n)).
  auto rank = [&](double p) {
    const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(count_)));
    const std::size_t idx = std::clamp<std::size_t>(k, 1, count_) - 1;
    std::nth_element(first, first + static_cast<std::ptrdiff_t>(idx), last);
    return scratch_[idx];
  };
  s.p50 = rank(0.50);
  s.p99 = rank(0.99);
  return s;
}

void LatencyWindow::clear() noexcept {
  next_ = 0;
  count_ = 0;
  max_ = 0.0;
}

}  // namespace sextant::runtime
