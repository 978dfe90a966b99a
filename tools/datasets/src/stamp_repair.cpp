#include "sextant/datasets/stamp_repair.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <vector>

namespace sextant::datasets {
namespace {
constexpr std::int64_t kMicro = 1'000'000;
constexpr std::int64_t kSignatureMinStamps = 1000;  // fewer: too little evidence for the signature
// [us] how far a stamp may run behind its predecessor in file order without being wrong:
// interleaved processes (FR-079, not affected by the defect, goes back up to 0.5 s, but by
// < 20 ms in most cases). Below the 90 ms that separate any two candidates.
constexpr std::int64_t kJitterUs = 20'000;
constexpr int kMaxCandidates = 6;  // u, u/10, ..., u/10^5

std::size_t count_backwards(std::span<const std::int64_t> t) {
  std::size_t n = 0;
  for (std::size_t k = 1; k < t.size(); ++k) n += t[k] < t[k - 1] ? 1 : 0;
  return n;
}
}  // namespace

StampRepairStats repair_dropped_leading_zeros(std::span<std::int64_t> utime) {
  StampRepairStats st;
  st.stamps = utime.size();
  for (const std::int64_t t : utime) st.below_100ms += (t % kMicro) < 100'000 ? 1 : 0;
  st.backwards_before = count_backwards(utime);
  st.backwards_after = st.backwards_before;
  if (static_cast<std::int64_t>(utime.size()) < kSignatureMinStamps || st.below_100ms != 0)
    return st;
  st.applied = true;
  const std::size_t n = utime.size();
  auto certain = [&](std::size_t k) { return utime[k] % 10 != 0; };
  // Runs of uncertain stamps between two certain ones (A before, B after, in file order) are
  // resolved together: each stamp picks one candidate so that the run, framed by A and B, is
  // as close to non-decreasing as possible (violations beyond kJitterUs summed), each shift
  // costing 1 us so that, among equally consistent choices, the fewest digits move.
  std::vector<std::array<std::int64_t, kMaxCandidates>> cand;
  std::vector<std::array<std::int64_t, kMaxCandidates>> cost;
  std::vector<std::array<int, kMaxCandidates>> from;
  std::vector<int> count;
  auto violation = [](std::int64_t earlier, std::int64_t later) {
    return std::max<std::int64_t>(0, earlier - later - kJitterUs);
  };
  std::size_t k = 0;
  while (k < n) {
    if (certain(k)) {
      ++k;
      continue;
    }
    const std::size_t begin = k;
    while (k < n && !certain(k)) ++k;
    const std::size_t len = k - begin;
    const bool has_a = begin > 0, has_b = k < n;
    const std::int64_t a = has_a ? utime[begin - 1] : 0, b = has_b ? utime[k] : 0;
    cand.assign(len, {});
    cost.assign(len, {});
    from.assign(len, {});
    count.assign(len, 0);
    for (std::size_t i = 0; i < len; ++i) {
      const std::int64_t t = utime[begin + i], sec = t / kMicro, u = t % kMicro;
      for (std::int64_t d = 1; d <= 100'000 && u % d == 0 && u / d > 0 && count[i] < kMaxCandidates;
           d *= 10) {
        cand[i][static_cast<std::size_t>(count[i]++)] = sec * kMicro + u / d;
      }
      if (count[i] == 0) cand[i][static_cast<std::size_t>(count[i]++)] = t;
    }
    for (std::size_t i = 0; i < len; ++i) {
      for (int j = 0; j < count[i]; ++j) {
        const std::int64_t c = cand[i][static_cast<std::size_t>(j)];
        std::int64_t local = j;  // 1 us per decade shifted
        if (i + 1 == len && has_b) local += violation(c, b);
        if (i == 0) {
          cost[i][static_cast<std::size_t>(j)] = local + (has_a ? violation(a, c) : 0);
          from[i][static_cast<std::size_t>(j)] = -1;
          continue;
        }
        std::int64_t best = -1;
        for (int p = 0; p < count[i - 1]; ++p) {
          const std::int64_t v = cost[i - 1][static_cast<std::size_t>(p)] +
                                 violation(cand[i - 1][static_cast<std::size_t>(p)], c);
          if (best < 0 || v < best) {
            best = v;
            from[i][static_cast<std::size_t>(j)] = p;
          }
        }
        cost[i][static_cast<std::size_t>(j)] = best + local;
      }
    }
    int j = 0;
    for (int q = 1; q < count[len - 1]; ++q) {
      if (cost[len - 1][static_cast<std::size_t>(q)] < cost[len - 1][static_cast<std::size_t>(j)])
        j = q;
    }
    for (std::size_t i = len; i-- > 0;) {
      const std::int64_t c = cand[i][static_cast<std::size_t>(j)];
      if (c != utime[begin + i]) ++st.repaired;
      utime[begin + i] = c;
      j = from[i][static_cast<std::size_t>(j)];
    }
  }
  st.backwards_after = count_backwards(utime);
  return st;
}

}  // namespace sextant::datasets
