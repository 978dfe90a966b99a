#include "sextant/datasets/scan_matching.hpp"

#include <algorithm>
#include <cstring>
#include <string>
#include <string_view>
#include <unordered_map>

namespace sextant::datasets {
namespace {

// The ranges' bytes as the key: bitwise equality is what "identical ranges" means here.
std::string_view key_of(const LaserScanRecord& s) {
  return {reinterpret_cast<const char*>(s.ranges.data()), s.ranges.size() * sizeof(float)};
}

}  // namespace

std::vector<ScanMatch> match_scans_by_ranges(const std::vector<LaserScanRecord>& raw,
                                             const std::vector<LaserScanRecord>& corrected,
                                             std::size_t* unmatched) {
  std::unordered_map<std::string_view, std::vector<std::size_t>> by_ranges;
  by_ranges.reserve(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) by_ranges[key_of(raw[i])].push_back(i);

  std::vector<ScanMatch> matches;
  matches.reserve(corrected.size());
  std::size_t missing = 0;
  std::size_t previous = 0;
  for (std::size_t c = 0; c < corrected.size(); ++c) {
    auto it = by_ranges.find(key_of(corrected[c]));
    if (it == by_ranges.end()) {
      ++missing;
      continue;
    }
    const std::vector<std::size_t>& candidates = it->second;  // ascending
    auto at = std::lower_bound(candidates.begin(), candidates.end(), previous);
    std::size_t raw_index = at != candidates.end() ? *at : candidates.front();
    matches.push_back({c, raw_index});
    previous = raw_index;
  }
  if (unmatched != nullptr) *unmatched = missing;
  return matches;
}

}  // namespace sextant::datasets
