#include "sextant/trajectory_eval/localization_trials.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

namespace sextant::trajectory_eval {

double reference_self_fit(const RadishRun& run, const map_io::GridMap& map, std::size_t scan,
                          const Pose2& base) {
  const auto& s = run.raw.front_scans[scan];
  const Pose2 laser = particle_filter::compose(base, {run.laser_offset_x, 0.0, 0.0});
  const int reach = static_cast<int>(std::ceil(kSelfFitDistance / map.resolution));
  const double c = std::cos(laser.theta), sn = std::sin(laser.theta);
  std::size_t hits = 0, near = 0;
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    const double r = s.ranges[i];
    if (!(r > 0.0) || !(r < s.max_range)) continue;
    ++hits;
    const double a = s.angle_min + static_cast<double>(i) * s.angle_increment;
    const double lx = r * std::cos(a), ly = r * std::sin(a);
    const double x = laser.x + c * lx - sn * ly, y = laser.y + sn * lx + c * ly;
    const int col = static_cast<int>(std::floor((x - map.origin_x) / map.resolution));
    const int row = static_cast<int>(std::floor((y - map.origin_y) / map.resolution));
    bool found = false;
    for (int dr = -reach; dr <= reach && !found; ++dr) {
      for (int dc = -reach; dc <= reach && !found; ++dc) {
        found = map.contains(col + dc, row + dr) && map.at(col + dc, row + dr) >= 50 &&
                std::hypot(dc, dr) * map.resolution <= kSelfFitDistance + 0.5 * map.resolution;
      }
    }
    near += found ? 1 : 0;
  }
  return hits > 0 ? static_cast<double>(near) / static_cast<double>(hits) : 0.0;
}

std::size_t drop_inconsistent_references(RadishRun& run, const map_io::GridMap& map) {
  const std::size_t n = run.reference.size();
  std::vector<bool> bad(n, false);
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!run.reference[i] ||
        reference_self_fit(run, map, i, *run.reference[i]) >= kMinReferenceSelfFit)
      continue;
    bad[i] = true;
    ++dropped;
  }
  if (dropped == 0) return 0;
  // Scans whose dense reference was carried from a dropped pose: the nearest reference by index.
  std::optional<std::size_t> prev;
  std::vector<std::size_t> nearest(n, n);
  for (std::size_t i = 0; i < n; ++i) {
    if (run.reference[i]) prev = i;
    if (prev) nearest[i] = *prev;
  }
  std::optional<std::size_t> next;
  for (std::size_t i = n; i-- > 0;) {
    if (run.reference[i]) next = i;
    if (next && (nearest[i] == n || *next - i < i - nearest[i])) nearest[i] = *next;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (nearest[i] < n && bad[nearest[i]]) run.dense_reference_checked[i] = false;
  }
  return dropped;
}

std::vector<std::size_t> start_scans(std::size_t scans, int trials, std::size_t tail,
                                     std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::size_t> out;
  const std::size_t usable = scans > tail ? scans - tail : 1;
  for (int k = 0; k < trials; ++k) {
    const std::size_t lo = usable * static_cast<std::size_t>(k) / static_cast<std::size_t>(trials);
    const std::size_t hi = std::max(
        lo + 1, usable * static_cast<std::size_t>(k + 1) / static_cast<std::size_t>(trials));
    out.push_back(lo + rng() % (hi - lo));
  }
  return out;
}

std::vector<std::size_t> global_start_scans(const RadishRun& run, int trials, std::uint64_t seed) {
  return start_scans(run.raw.front_scans.size(), trials, 600, seed);
}

std::vector<std::size_t> kidnap_start_scans(const RadishRun& run, int trials, std::uint64_t seed) {
  return start_scans(run.raw.front_scans.size(), trials, 1500, seed + 7);
}

OfflineOptions global_trial(OfflineOptions o, std::size_t start, std::uint64_t filter_seed) {
  o.filter.seed = filter_seed;
  o.start_scan = start;
  o.global_init = true;
  o.max_updates = kGlobalTrialUpdates;
  return o;
}

OfflineOptions kidnap_trial(OfflineOptions o, const RadishRun& run, std::size_t start,
                            std::uint64_t filter_seed) {
  o.filter.seed = filter_seed;
  o.start_scan = start;
  o.init_pose = run.dense_reference[start];
  o.cut_at_update = kKidnapTrackUpdates;
  o.cut_seconds = kKidnapCutSeconds;
  o.max_updates = kKidnapTrackUpdates + kKidnapAfterUpdates;
  return o;
}

namespace {
bool off_bounds(const OfflineStep& s, const RadishRun& run) {
  const Pose2& ref = run.dense_reference[s.scan];
  return pos_err(s.pose, ref) >= kSettledXy || ang_err(s.pose, ref) >= kSettledTheta;
}
}  // namespace

int settled_after(const std::vector<OfflineStep>& steps, const RadishRun& run, bool after_cut,
                  bool checked_reference) {
  int settled = -1;
  std::size_t base = 0;
  bool have_base = false;
  for (const auto& s : steps) {
    if (s.after_cut != after_cut) continue;
    if (!have_base) {
      base = s.updates;
      have_base = true;
    }
    if (!s.updated) continue;
    if (checked_reference && !run.dense_reference_checked[s.scan]) continue;
    const bool ok = !off_bounds(s, run);
    if (ok && settled < 0) settled = static_cast<int>(s.updates - base);
    if (!ok) settled = -1;
  }
  return settled;
}

FalseLocalized false_localized(const std::vector<OfflineStep>& steps, const RadishRun& run,
                               bool after_cut, bool checked_reference) {
  FalseLocalized out;
  int current = 0;
  for (const auto& s : steps) {
    if (s.after_cut != after_cut || !s.updated) continue;
    const bool judged = !checked_reference || run.dense_reference_checked[s.scan];
    const bool wrong = s.localized && (judged ? off_bounds(s, run) : current > 0);
    if (wrong) {
      ++out.updates;
      out.longest = std::max(out.longest, ++current);
    } else {
      current = 0;
    }
  }
  return out;
}

}  // namespace sextant::trajectory_eval
