#pragma once
// The once-per-scan miss update of a run of cells that lie next to each other in memory: the
// part of a 4-connected walk inside one row (occupancy_grid.cpp walks a beam row by row). Cells
// are the grid's packed int16 (log-odds << 2 | observed << 1), stamps its per-cell scan bytes;
// a cell whose stamp is already the scan's is left alone (updated earlier in this scan, or hit).
//
// With SSE2 (every x86-64) eight cells go per step, branch-free: a beam's visits cost no
// mispredicted branch (the cell-by-cell walk branches on the stamp and on the x / y step, both
// unpredictable near the sensor and on diagonal beams). The eight-cell window reads and writes
// back up to seven cells past the run, unchanged: the caller guarantees the window lies inside
// memory only it writes (its thread's range), or takes free_run_scalar.
#include <cstddef>
#include <cstdint>

#include "sextant/occupancy_grid/bresenham.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace sextant::occupancy_grid {

// One miss: cell = max((cell | observed) + inc4, bound4), -32768 <= inc4 < 0 (GridConfig::validate:
// the SSE2 path holds it in 16 bits).
struct MissUpdate {
  std::int32_t inc4 = 0;    // miss increment << 2
  std::int32_t bound4 = 0;  // (clamp_min log-odds << 2) | observed
  std::uint8_t scan = 1;    // the scan's stamp
};

// Cells [a, a + len) one by one; returns the cells updated (stamp not yet the scan's).
[[nodiscard]] inline std::uint32_t free_run_scalar(std::int16_t* cells, std::uint8_t* stamps,
                                                   std::ptrdiff_t a, std::ptrdiff_t len,
                                                   const MissUpdate& u) noexcept {
  std::uint32_t fresh = 0;
  for (std::ptrdiff_t i = a; i < a + len; ++i) {
    if (stamps[i] == u.scan) continue;
    stamps[i] = u.scan;
    const std::int32_t moved = (cells[i] | 2) + u.inc4;
    cells[i] = static_cast<std::int16_t>(moved > u.bound4 ? moved : u.bound4);
    ++fresh;
  }
  return fresh;
}

// The rows of a 4-connected walk (bresenham.hpp Line4Rows): `count` visits from linear index p,
// which has k more x steps in its row, t the decision value at the walk's next y step; x steps
// go +1 (kRight) or -1, y steps ys. Each row's cells are one run, updated eight per step with
// SSE2 where the window stays inside [lo, hi), the cells the caller may write, cell by cell
// otherwise. Returns the cells updated.
template <bool kRight>
[[nodiscard]] inline std::uint64_t free_rows(std::int16_t* __restrict cells,
                                             std::uint8_t* __restrict stamps, std::ptrdiff_t p,
                                             std::int64_t k, std::int64_t t, std::int64_t count,
                                             std::ptrdiff_t ys, const Line4Rows& rows,
                                             std::ptrdiff_t lo, std::ptrdiff_t hi,
                                             const MissUpdate& u) noexcept {
  const std::int64_t q = rows.q, rem = rows.rem, add_x = rows.add_x;
  std::uint64_t fresh_scalar = 0;
#if defined(__SSE2__)
  // 8 x 0xff then 8 x 0: the n bytes before kLanes[8] are the lanes of a run of n.
  alignas(16) static constexpr std::uint8_t kLanes[16] = {255, 255, 255, 255, 255, 255, 255, 255,
                                                          0,   0,   0,   0,   0,   0,   0,   0};
  const __m128i scan = _mm_set1_epi8(static_cast<char>(u.scan));
  // (cell | 2) + inc4 saturates at -32768 where the exact sum would be lower, and the bound
  // (>= -32768) then wins as it would have: the same result as the int32 sum.
  const __m128i inc = _mm_set1_epi16(static_cast<std::int16_t>(u.inc4));
  const __m128i bound = _mm_set1_epi16(static_cast<std::int16_t>(u.bound4));
  const __m128i observed = _mm_set1_epi16(2);
  const __m128i one = _mm_set1_epi8(1);
  __m128i fresh_sum = _mm_setzero_si128();
  // Windows [w, w + 8) with w - lo <= span (unsigned) lie inside [lo, hi); none if hi - lo < 8
  // (then lo = hi: every w < hi fails).
  std::size_t span = 0;
  if (hi - lo >= 8)
    span = static_cast<std::size_t>(hi - 8 - lo);
  else
    lo = hi;
  // Cells [w, w + n), 1 <= n <= 8, through the window [w, w + 8). Stamps never exceed the
  // scan's within a stamp cycle (occupancy_grid.cpp resets every stamp set when it wraps), so
  // the run's lanes take max(stamp, scan) and the others max(stamp, 0); unchanged stamps mark
  // the lanes to keep.
  const auto window = [&](std::ptrdiff_t w, std::int64_t n) {
    const __m128i lanes = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(kLanes + 8 - n));
    __m128i* const sp = reinterpret_cast<__m128i*>(stamps + w);
    __m128i* const cp = reinterpret_cast<__m128i*>(cells + w);
    const __m128i st = _mm_loadl_epi64(sp);
    const __m128i st_new = _mm_max_epu8(st, _mm_and_si128(lanes, scan));
    _mm_storel_epi64(sp, st_new);
    const __m128i keep = _mm_cmpeq_epi8(st_new, st);  // 0xff: not updated (all of bytes 8..15)
    const __m128i c = _mm_loadu_si128(cp);
    const __m128i moved = _mm_max_epi16(_mm_adds_epi16(_mm_or_si128(c, observed), inc), bound);
    const __m128i keep16 = _mm_unpacklo_epi8(keep, keep);
    _mm_storeu_si128(cp, _mm_or_si128(_mm_and_si128(keep16, c), _mm_andnot_si128(keep16, moved)));
    fresh_sum =
        _mm_add_epi64(fresh_sum, _mm_sad_epu8(_mm_andnot_si128(keep, one), _mm_setzero_si128()));
  };
  const auto run = [&](std::ptrdiff_t a, std::int64_t len) {  // cells [a, a + len)
    if (len <= 8 && static_cast<std::size_t>(a - lo) <= span) {
      window(a, len);
      return;
    }
    for (std::ptrdiff_t w = a; w < a + len; w += 8) {  // a long run, or one near lo or hi
      const std::int64_t n = a + len - w < 8 ? a + len - w : 8;
      if (static_cast<std::size_t>(w - lo) <= span)
        window(w, n);
      else
        fresh_scalar += free_run_scalar(cells, stamps, w, n, u);
    }
  };
#else
  (void)lo;
  (void)hi;
  const auto run = [&](std::ptrdiff_t a, std::int64_t len) {
    fresh_scalar += free_run_scalar(cells, stamps, a, len, u);
  };
#endif
  // Every row but the last: k + 1 cells, then the y step from the run's last cell.
  while (k + 1 < count) {
    run(kRight ? p : p - k, k + 1);
    count -= k + 1;
    p += (kRight ? k : -k) + ys;
    // line4_next_row without a branch (t, rem < 2^56: t - rem cannot overflow).
    const std::int64_t below = (t - rem) >> 63;  // -1 if t < rem
    t += (add_x & below) - rem;
    k = q - below;
  }
  run(kRight ? p : p - (count - 1), count);
#if defined(__SSE2__)
  // Fresh lanes are among the low 8 bytes, so the sums are in the low 64 bits.
  return fresh_scalar + static_cast<std::uint64_t>(_mm_cvtsi128_si64(fresh_sum));
#else
  return fresh_scalar;
#endif
}

}  // namespace sextant::occupancy_grid
