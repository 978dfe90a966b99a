#pragma once
// Pair scans of a raw log with the scans of its *-corrected log (MANIFEST.md: every corrected
// scan is one of the raw scans with identical ranges; the timestamps differ), so the corrected
// laser_pose becomes the reference pose of the raw scan.
#include <cstddef>
#include <vector>

#include "sextant/datasets/carmen_records.hpp"

namespace sextant::datasets {

struct ScanMatch {
  std::size_t corrected_index = 0;  // into `corrected`
  std::size_t raw_index = 0;        // into `raw`
};

// For each corrected scan, the raw scan with bitwise-identical ranges (same count, same floats).
// Ties (repeated identical scans) resolve to the first raw scan at or after the previous match,
// so the matching is monotonic in file order when possible. Corrected scans without a raw
// twin are left out; `unmatched` (if given) receives their count.
[[nodiscard]] std::vector<ScanMatch> match_scans_by_ranges(
    const std::vector<LaserScanRecord>& raw, const std::vector<LaserScanRecord>& corrected,
    std::size_t* unmatched = nullptr);

}  // namespace sextant::datasets
