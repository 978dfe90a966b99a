#pragma once
// Repair of CARMEN timestamps whose microsecond field lost its leading zeros.
//
// intel.clf.bz2 was written by a logger that printed the microseconds of each ipc (and logger)
// timestamp without zero padding and then padded the text on the right: a true time of
// 137.069049 s appears as "137.690490", 137.004521 as "137.452100". Evidence: not one of the
// log's 40,546 ODOM/FLASER stamps has a fraction below 0.1 s (about 4,000 expected), stamps
// ending in "0" are twice as frequent as any other digit, and the stamps that jump backwards
// in file order (602 ODOM, 631 FLASER) become monotonic once read this way. Sorting such
// records by their stamp moves about 10 % of the odometry up to 0.9 s into the future: ODOM
// interpolated at the scan times then disagrees with the FLASER-embedded odometry by up to
// 0.76 m / 51 deg (p99 173 mm / 6.7 deg; after the repair p99 25 mm / 1.3 deg).
//
// Rule (applied only when the signature is there: >= 1000 stamps and none with a fraction below
// 0.1 s; FR-079 has 1,425 such stamps and is left untouched):
//   a stamp whose microsecond field u ends in k >= 1 zeros has the candidates u, u/10, ...,
//   u/10^k (the true value had up to k leading zeros); stamps with u % 10 != 0 are certain.
//   each run of uncertain stamps between two certain ones (file order) is resolved together:
//   the choice that makes the run, framed by its certain neighbours, closest to
//   non-decreasing (backward steps beyond 20 ms of process interleaving summed) wins; among
//   equally consistent choices the one shifting fewest digits (a consistent logged value is
//   kept). What cannot be told apart: a shifted value that still fits between its certain
//   neighbours (its error is then below the gap to the next certain stamp).
#include <cstddef>
#include <cstdint>
#include <span>

namespace sextant::datasets {

struct StampRepairStats {
  std::size_t stamps = 0;            // stamps looked at
  std::size_t below_100ms = 0;       // stamps with a fraction < 0.1 s (0 = the signature)
  bool applied = false;              // the signature was found and the rule applied
  std::size_t repaired = 0;          // stamps changed
  std::size_t backwards_before = 0;  // stamps earlier than their predecessor in file order
  std::size_t backwards_after = 0;
};

// `utime` [us, >= 0]: every timestamp of the log in FILE order (all message kinds interleaved
// as written); rewritten in place when the signature is found.
StampRepairStats repair_dropped_leading_zeros(std::span<std::int64_t> utime);

}  // namespace sextant::datasets
