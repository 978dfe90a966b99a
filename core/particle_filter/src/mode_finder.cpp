#include "sextant/particle_filter/mode_finder.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace sextant::particle_filter {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

std::string ModeFinderConfig::validate() const {
  if (!(bin_xy > 0.0) || !std::isfinite(bin_xy)) return "mode.bin_xy: must be finite and > 0";
  if (theta_bins < 1 || theta_bins > 3600) return "mode.theta_bins: must be in [1, 3600]";
  if (!(min_weight >= 0.0 && min_weight <= 1.0)) return "mode.min_weight: must be in [0, 1]";
  return "";
}

ModeFinder::ModeFinder(std::size_t capacity)
    : capacity_(capacity == 0 ? 1 : capacity), bins_(capacity_) {
  for (auto* v : {&bin_of_particle_, &bin_label_, &bfs_queue_}) v->assign(capacity_, 0);
  for (auto* v : {&bin_weight_, &label_w_, &label_x_, &label_y_, &label_s_, &label_c_})
    v->assign(capacity_, 0.0);
  label_n_.assign(capacity_, 0);
}

ModeSummary ModeFinder::find(std::span<const double> x, std::span<const double> y,
                             std::span<const double> theta, std::span<const double> w,
                             const ModeFinderConfig& config) noexcept {
  ModeSummary out;
  const std::size_t n = std::min({x.size(), y.size(), theta.size(), w.size(), capacity_});
  bins_.clear();
  if (n == 0) return out;
  const double inv = 1.0 / config.bin_xy;
  const std::int64_t nt = config.theta_bins;
  const double inv_t = static_cast<double>(nt) / (2.0 * kPi);
  for (std::size_t i = 0; i < n; ++i) {
    std::int64_t bt = 0;
    if (nt > 1) {
      bt = bin_index((wrap_angle(theta[i]) + kPi) * inv_t);
      bt = ((bt % nt) + nt) % nt;  // theta = pi lands on bin nt: wraps to 0
    }
    // Never -1: at most n <= capacity distinct bins.
    bin_of_particle_[i] =
        bins_.insert(BinTable::pack(bin_index(x[i] * inv), bin_index(y[i] * inv), bt));
  }
  const std::size_t nb = bins_.size();
  for (std::size_t b = 0; b < nb; ++b) {
    bin_weight_[b] = 0.0;
    bin_label_[b] = -1;
  }
  for (std::size_t i = 0; i < n; ++i)
    bin_weight_[static_cast<std::size_t>(bin_of_particle_[i])] += w[i];
  // Components by breadth-first search over the touching bins.
  const int dt_max = nt > 1 ? 1 : 0;
  std::int32_t labels = 0;
  for (std::size_t start = 0; start < nb; ++start) {
    if (bin_label_[start] >= 0) continue;
    const std::int32_t label = labels++;
    std::size_t head = 0, tail = 0;
    bfs_queue_[tail++] = static_cast<std::int32_t>(start);
    bin_label_[start] = label;
    while (head < tail) {
      const auto b = static_cast<std::size_t>(bfs_queue_[head++]);
      const std::uint64_t key = bins_.key(b);
      constexpr std::int64_t kOffset = 1 << 20;
      constexpr std::uint64_t kMask = (1u << 21) - 1u;
      const auto bx = static_cast<std::int64_t>((key >> 42) & kMask) - kOffset;
      const auto by = static_cast<std::int64_t>((key >> 21) & kMask) - kOffset;
      const auto bt = static_cast<std::int64_t>(key & kMask) - kOffset;
      for (int dt = -dt_max; dt <= dt_max; ++dt) {
        const std::int64_t t = nt > 1 ? ((bt + dt) % nt + nt) % nt : 0;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            if (dx == 0 && dy == 0 && t == bt) continue;
            const std::int32_t nbi = bins_.find(BinTable::pack(bx + dx, by + dy, t));
            if (nbi >= 0 && bin_label_[static_cast<std::size_t>(nbi)] < 0) {
              bin_label_[static_cast<std::size_t>(nbi)] = label;
              bfs_queue_[tail++] = nbi;
            }
          }
        }
      }
    }
  }
  const auto nl = static_cast<std::size_t>(labels);
  for (std::size_t l = 0; l < nl; ++l) {
    label_w_[l] = label_x_[l] = label_y_[l] = label_s_[l] = label_c_[l] = 0.0;
    label_n_[l] = 0;
  }
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto l = static_cast<std::size_t>(label_of(i));
    label_w_[l] += w[i];
    label_x_[l] += w[i] * x[i];
    label_y_[l] += w[i] * y[i];
    label_s_[l] += w[i] * std::sin(theta[i]);
    label_c_[l] += w[i] * std::cos(theta[i]);
    ++label_n_[l];
    total += w[i];
  }
  out.clusters = labels;
  if (!(total > 0.0) || !std::isfinite(total)) return out;
  // The two heaviest; ties keep the lower label (the first found).
  std::int32_t first = -1, second = -1;
  for (std::size_t l = 0; l < nl; ++l) {
    const auto li = static_cast<std::int32_t>(l);
    if (label_w_[l] / total >= config.min_weight) ++out.modes;
    if (first < 0 || label_w_[l] > label_w_[static_cast<std::size_t>(first)]) {
      second = first;
      first = li;
    } else if (second < 0 || label_w_[l] > label_w_[static_cast<std::size_t>(second)]) {
      second = li;
    }
  }
  auto mode = [&](std::int32_t label) {
    Mode m;
    const auto l = static_cast<std::size_t>(label);
    m.weight = label_w_[l] / total;
    m.particles = label_n_[l];
    if (label_w_[l] > 0.0)
      m.pose = {label_x_[l] / label_w_[l], label_y_[l] / label_w_[l],
                std::atan2(label_s_[l], label_c_[l])};
    return m;
  };
  out.best_label = first;
  out.top[0] = mode(first);
  if (second >= 0) out.top[1] = mode(second);
  return out;
}

}  // namespace sextant::particle_filter
