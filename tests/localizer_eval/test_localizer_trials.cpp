// Kidnapping on the real MIT CSAIL log with the filter's defaults, scored as
// sextant-localize-eval --mode kidnap scores it (localization_trials.hpp): a seeded subset of
// trials that fits in CI time. The defaults were chosen on Intel and FR-079 (out-of-sample here;
// core/particle_filter/README.md). Measured with sextant-localize-eval --mode kidnap --trials 8
// --seed 3 (the same trials): defaults recover after 17 41 3 8 5 6 4 2 updates (median 5.5), no
// false localized run longer than 5 updates; --recovery 0.001,0.1,0.01 (alpha_fast 0.1): 23 41 37
// 18 12 14 7 7 (median 16); --localized-inliers 0 (no scan check): 3 of 8 trials report
// `localized` at the old place for up to 41 updates after the cut.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "sextant/trajectory_eval/localization_trials.hpp"
#include "sextant/trajectory_eval/map_from_log.hpp"
#include "sextant/trajectory_eval/offline_localization.hpp"
#include "sextant/trajectory_eval/radish_log.hpp"

namespace te = sextant::trajectory_eval;
namespace pf = sextant::particle_filter;

namespace {

TEST(LocalizerRealKidnap, CsailRecoversWithDefaultsAndIsNeverFalselyLocalized) {
  const std::string dir = SEXTANT_SHARED_DATA_DIR "/radish/";
  for (const char* f : {"mit-csail.clf.bz2", "csail-corrected.log.gz"}) {
    if (!std::filesystem::exists(dir + f)) GTEST_SKIP() << "missing " << dir << f;
  }
  te::RadishRun run;
  ASSERT_EQ(te::load_radish_run(dir + "mit-csail.clf.bz2", dir + "csail-corrected.log.gz", run),
            "");
  sextant::map_io::GridMap map;
  ASSERT_EQ(te::build_map_from_scans(run.corrected.front_scans, te::MapBuildOptions{}, map), "");
  EXPECT_EQ(te::drop_inconsistent_references(run, map), 5u);  // the fast turns (README)
  const pf::GridView view{map.width,    map.height,   map.resolution,
                          map.origin_x, map.origin_y, map.cells.data()};
  te::OfflineOptions base;  // the filter's defaults, the eval tool's particle count and odometry
  base.filter.max_particles = 20000;
  base.flaser_odometry = true;
  const int trials = 8;
  int recovered = 0, false_localized = 0;
  std::vector<int> settled_at;
  std::size_t k = 0;
  for (const std::size_t start : te::kidnap_start_scans(run, trials, 3)) {
    const auto steps =
        te::run_offline(run, view, te::kidnap_trial(base, run, start, 3 * 2000 + k++));
    const int settled = te::settled_after(steps, run, true, true);
    const te::FalseLocalized fl = te::false_localized(steps, run, true, true);
    std::printf(
        "csail kidnap trial %zu (start scan %zu): recovered after %d updates, false localized %d "
        "updates\n",
        k, start, settled, fl.longest);
    recovered += settled >= 0 && settled <= 50 ? 1 : 0;
    settled_at.push_back(settled < 0 ? 1000 : settled);
    false_localized += fl.longest > te::kFalseLocalizedUpdates ? 1 : 0;
  }
  EXPECT_GE(recovered, 7) << "of " << trials;
  EXPECT_EQ(false_localized, 0);
  // The sensor reset fires within a few updates of the kidnapping: median <= 10 updates.
  std::sort(settled_at.begin(), settled_at.end());
  EXPECT_LE(settled_at[settled_at.size() / 2 - 1], 10);
  EXPECT_LE(settled_at[settled_at.size() / 2], 10);
}

}  // namespace
