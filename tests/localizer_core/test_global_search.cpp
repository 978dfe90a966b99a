// Scan-driven global initialisation (best N of K*N uniform candidates) and the sensor reset
// that re-runs it after a kidnapping, in the drawn world with ground truth.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/particle_filter/particle_filter.hpp"
#include "synthetic_world.hpp"

namespace pf = sextant::particle_filter;
namespace lt = sextant::localizer_test;

namespace {

using lt::SimRun;

const lt::World& world() {
  static const lt::World w = lt::make_world();
  return w;
}

const SimRun& run() {
  static const SimRun r = lt::make_sim_run(world(), 4048, {-2.0, 5.0, 0.5});
  return r;
}

pf::ScanView view(const lt::Scan& s, std::int64_t utime) { return lt::scan_view(s, utime); }

std::int64_t step_utime(std::size_t k) {
  return 1'000'000 + static_cast<std::int64_t>(k) * 200'000;
}

bool near(const pf::Pose2& p, const pf::Pose2& t) {
  return std::hypot(p.x - t.x, p.y - t.y) < 0.3 &&
         std::abs(pf::wrap_angle(p.theta - t.theta)) < 0.17;
}

pf::ParticleFilterConfig config(int candidates) {
  pf::ParticleFilterConfig c;
  c.max_particles = 2000;
  c.min_particles = 300;
  c.seed = 5;
  c.update_min_d = 0.0;
  c.motion = {0.2, 0.2, 0.2, 0.2, 0.0, 0.0};  // the drawn world's odometry is noisier than Intel's
  c.update_max_interval =
      0.0;  // floors and timed updates off: see small_config() in test_particle_filter.cpp
  c.measurement.sigma_hit = 0.2;
  c.max_beams = 60;
  c.global_candidates_per_particle = candidates;
  return c;
}

// Particles within 0.3 m / 10 deg of the truth right after the first update of a global start.
int near_truth_after_first_update(int candidates, std::uint64_t* searches) {
  const SimRun& r = run();
  pf::ParticleFilter f(config(candidates), world().view());
  f.init_global();
  f.add_odometry(step_utime(0), r.odom[0]);
  EXPECT_EQ(f.update(view(r.scans[0], step_utime(0))), pf::UpdateResult::kUpdated);
  *searches = f.stats().global_candidate_searches;
  int near_truth = 0;
  for (int i = 0; i < f.particle_count(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    near_truth += near({f.x()[k], f.y()[k], f.theta()[k]}, r.truth[0]) ? 1 : 0;
  }
  return near_truth;
}

TEST(LocalizerGlobalSearch, CandidatesConcentrateTheStartOnScanConsistentPoses) {
  std::uint64_t s1 = 0, s100 = 0;
  const int plain = near_truth_after_first_update(1, &s1);
  const int searched = near_truth_after_first_update(100, &s100);
  EXPECT_EQ(s1, 0u);
  EXPECT_EQ(s100, 1u);
  // Uniform: 2000 * pi (0.3 m)^2 / ~180 m^2 free * (20/360) ~ 0.2 expected near the truth.
  // Best 2000 of 200,000 scored candidates (~17 of them near the truth): after the update's
  // resampling the set sits on the truth. (At 30 per particle, ~5 near the truth, it often
  // misses it: the README's figures use K = 100 for that reason.)
  EXPECT_LE(plain, 5);
  EXPECT_GE(searched, 1000) << "plain " << plain;
}

TEST(LocalizerGlobalSearch, GlobalStartConvergesWithinFiveUpdates) {
  const SimRun& r = run();
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    pf::ParticleFilterConfig c = config(100);
    c.seed = seed;
    pf::ParticleFilter f(c, world().view());
    f.init_global();
    int settled = -1;
    for (std::size_t k = 0; k < 40; ++k) {
      f.add_odometry(step_utime(k), r.odom[k]);
      (void)f.update(view(r.scans[k], step_utime(k)));
      const bool ok = near(f.estimate().pose, r.truth[k]);
      if (ok && settled < 0) settled = static_cast<int>(k);
      if (!ok) settled = -1;
    }
    EXPECT_GE(settled, 0) << "seed " << seed;
    EXPECT_LE(settled, 5) << "seed " << seed;
  }
}

TEST(LocalizerGlobalSearch, SensorResetRecoversFromKidnappingWithoutAllocating) {
  const SimRun& r = run();
  pf::ParticleFilterConfig c = config(30);
  c.alpha_slow = 0.001;
  c.alpha_fast = 0.1;
  c.recovery_ratio = 0.01;  // no uniform injection: the reset alone must do it
  c.sensor_reset_ratio = 0.6;
  pf::ParticleFilter f(c, world().view());
  f.init_gaussian(r.truth[0], Eigen::Vector3d(0.01, 0.01, 0.0025).asDiagonal());
  const std::size_t cut = 30, resume = 140;
  std::int64_t t = 0;
  for (std::size_t k = 0; k < cut; ++k) {
    f.add_odometry(step_utime(k), r.odom[k]);
    (void)f.update(view(r.scans[k], step_utime(k)));
    t = step_utime(k);
  }
  ASSERT_TRUE(near(f.estimate().pose, r.truth[cut - 1]));
  EXPECT_EQ(f.stats().global_candidate_searches, 0u) << "no reset while tracking";
  f.reset_odometry();  // no odometry across the cut
  int recovered = -1;
  std::size_t allocations = 0;
  for (std::size_t k = resume; k < r.truth.size(); ++k) {
    t += 200'000;
    f.add_odometry(t, r.odom[k]);
    sextant::AllocationScope scope;
    (void)f.update(view(r.scans[k], t));
    allocations += scope.count();
    const bool ok = near(f.estimate().pose, r.truth[k]);
    if (ok && recovered < 0) recovered = static_cast<int>(k - resume);
    if (!ok) recovered = -1;
  }
  EXPECT_GE(f.stats().global_candidate_searches, 1u);
  EXPECT_EQ(f.stats().injected_particles, 0u);
  EXPECT_GE(recovered, 0) << "never recovered";
  EXPECT_LE(recovered, 50);
  EXPECT_EQ(allocations, 0u);
}

TEST(LocalizerGlobalSearch, ValidateNamesTheNewFields) {
  pf::ParticleFilterConfig c;
  c.global_candidates_per_particle = 0;
  EXPECT_NE(c.validate().find("global_candidates_per_particle"), std::string::npos);
  c = {};
  c.uniform_min_obstacle_distance = -1.0;
  EXPECT_NE(c.validate().find("uniform_min_obstacle_distance"), std::string::npos);
  c = {};
  c.sensor_reset_ratio = 1.0;
  EXPECT_NE(c.validate().find("sensor_reset_ratio"), std::string::npos);
  c = {};
  c.unlocalized_likelihood_exponent = 0.0;
  EXPECT_NE(c.validate().find("unlocalized_likelihood_exponent"), std::string::npos);
}

}  // namespace
