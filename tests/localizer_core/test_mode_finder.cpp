// Mode detection: clusters of constructed clouds against hand-computed weights and means, heading
// wrap-around, connectivity, no allocation; and the filter in a point-symmetric world, where the
// scan cannot tell the two symmetric poses apart: two modes, `localized` false.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/particle_filter/mode_finder.hpp"
#include "sextant/particle_filter/particle_filter.hpp"
#include "synthetic_world.hpp"

namespace pf = sextant::particle_filter;
namespace lt = sextant::localizer_test;

namespace {

struct Cloud {
  std::vector<double> x, y, theta, w;
  void add(double px, double py, double pt, double pw) {
    x.push_back(px);
    y.push_back(py);
    theta.push_back(pt);
    w.push_back(pw);
  }
};

pf::ModeSummary find(pf::ModeFinder& f, const Cloud& c, const pf::ModeFinderConfig& cfg = {}) {
  return f.find(c.x, c.y, c.theta, c.w, cfg);
}

TEST(LocalizerModeFinder, ThreeClustersWeightsAndMeans) {
  Cloud c;
  // A: three particles in one 0.5 m bin, heading 0.1, weight 0.2 each (unnormalised below).
  c.add(1.10, 1.10, 0.1, 2.0);
  c.add(1.20, 1.10, 0.1, 2.0);
  c.add(1.10, 1.40, 0.1, 2.0);
  // B: two particles at (5.2, 5.2) with headings either side of +-pi (bins 15 and 0 of 16,
  // adjacent across the wrap): one cluster, circular mean pi.
  c.add(5.2, 5.2, M_PI - 0.05, 1.5);
  c.add(5.2, 5.2, -M_PI + 0.05, 1.5);
  // C: one particle far away.
  c.add(9.2, 1.2, 0.0, 1.0);
  pf::ModeFinder f(16);
  const pf::ModeSummary m = find(f, c);
  EXPECT_EQ(m.clusters, 3);
  EXPECT_EQ(m.modes, 3);  // 0.6, 0.3, 0.1 >= 0.05
  EXPECT_NEAR(m.top[0].weight, 0.6, 1e-12);
  EXPECT_EQ(m.top[0].particles, 3);
  EXPECT_NEAR(m.top[0].pose.x, (1.10 + 1.20 + 1.10) / 3.0, 1e-12);
  EXPECT_NEAR(m.top[0].pose.y, (1.10 + 1.10 + 1.40) / 3.0, 1e-12);
  EXPECT_NEAR(m.top[0].pose.theta, 0.1, 1e-12);
  EXPECT_NEAR(m.top[1].weight, 0.3, 1e-12);
  EXPECT_EQ(m.top[1].particles, 2);
  EXPECT_NEAR(m.top[1].pose.x, 5.2, 1e-12);
  EXPECT_NEAR(std::abs(pf::wrap_angle(m.top[1].pose.theta - M_PI)), 0.0, 1e-12);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(f.label_of(i), m.best_label);
  EXPECT_NE(f.label_of(3), m.best_label);
  EXPECT_EQ(f.label_of(3), f.label_of(4));

  pf::ModeFinderConfig strict;
  strict.min_weight = 0.2;
  EXPECT_EQ(find(f, c, strict).modes, 2);  // C (0.1) is a cluster, not a mode
}

TEST(LocalizerModeFinder, HeadingSeparatesModesAtTheSamePlace) {
  // The 90-degree look-alike at the same position: separate with heading bins, one without.
  Cloud c;
  for (int i = 0; i < 10; ++i) {
    c.add(3.1 + 0.02 * i, 4.1, 0.2 + 0.001 * i, 0.07);
    c.add(3.1 + 0.02 * i, 4.1, 0.2 + M_PI / 2 + 0.001 * i, 0.03);
  }
  pf::ModeFinder f(c.x.size());
  const pf::ModeSummary m = find(f, c);
  EXPECT_EQ(m.clusters, 2);
  EXPECT_EQ(m.modes, 2);
  EXPECT_NEAR(m.top[0].weight, 0.7, 1e-12);
  EXPECT_NEAR(m.top[1].weight, 0.3, 1e-12);
  EXPECT_NEAR(m.top[0].pose.theta, 0.2 + 0.0045, 1e-9);
  EXPECT_NEAR(m.top[1].pose.theta, 0.2 + M_PI / 2 + 0.0045, 1e-9);
  pf::ModeFinderConfig xy_only;
  xy_only.theta_bins = 1;
  const pf::ModeSummary one = find(f, c, xy_only);
  EXPECT_EQ(one.clusters, 1);
  EXPECT_NEAR(one.top[0].weight, 1.0, 1e-12);
  EXPECT_NEAR(one.top[1].weight, 0.0, 0.0);
}

TEST(LocalizerModeFinder, TouchingBinsJoinAGapSplits) {
  // Particles every 0.4 m along x occupy consecutive 0.5 m bins: one cluster however long.
  Cloud chain;
  for (int i = 0; i < 25; ++i) chain.add(0.05 + 0.4 * i, 2.25, 1.0, 1.0);
  pf::ModeFinder f(64);
  EXPECT_EQ(find(f, chain).clusters, 1);
  // Bins 0 and 2 (one empty bin between): two clusters; diagonal neighbours join.
  Cloud gap;
  gap.add(0.25, 0.25, 0.0, 1.0);
  gap.add(1.25, 0.25, 0.0, 1.0);
  EXPECT_EQ(find(f, gap).clusters, 2);
  gap.add(0.75, 0.75, 0.0, 1.0);  // touches both diagonally / sideways
  EXPECT_EQ(find(f, gap).clusters, 1);
  // Headings two bins apart (45 deg at 16 bins) with nothing between: two clusters.
  Cloud turn;
  turn.add(0.25, 0.25, 0.01, 1.0);
  turn.add(0.25, 0.25, 0.01 + M_PI / 4, 1.0);
  EXPECT_EQ(find(f, turn).clusters, 2);
  turn.add(0.25, 0.25, 0.01 + M_PI / 8, 1.0);
  EXPECT_EQ(find(f, turn).clusters, 1);
}

TEST(LocalizerModeFinder, EmptyAndZeroWeight) {
  pf::ModeFinder f(4);
  Cloud none;
  const pf::ModeSummary m = find(f, none);
  EXPECT_EQ(m.clusters, 0);
  EXPECT_EQ(m.best_label, -1);
  Cloud zero;
  zero.add(0.0, 0.0, 0.0, 0.0);
  const pf::ModeSummary z = find(f, zero);
  EXPECT_EQ(z.modes, 0);
  EXPECT_EQ(z.best_label, -1);
  pf::ModeFinderConfig bad;
  bad.theta_bins = 0;
  EXPECT_NE(bad.validate().find("mode.theta_bins"), std::string::npos);
  bad = {};
  bad.bin_xy = 0.0;
  EXPECT_NE(bad.validate().find("mode.bin_xy"), std::string::npos);
}

TEST(LocalizerModeFinder, FullCapacityOfDistinctBinsWithoutAllocating) {
  // 20,000 particles, all in distinct bins (uniform over 200 m x 200 m x 16 heading bins):
  // the worst case for the table and the search.
  const std::size_t n = 20000;
  Cloud c;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i)
    c.add(200.0 * u(rng), 200.0 * u(rng), M_PI * (2.0 * u(rng) - 1.0), u(rng));
  pf::ModeFinder f(n);
  (void)find(f, c);
  sextant::AllocationScope scope;
  const pf::ModeSummary m = find(f, c);
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GT(m.clusters, 1000);
  double sum = 0.0;
  for (double w : c.w) sum += w;
  EXPECT_GT(m.top[0].weight, 0.0);
  EXPECT_LE(m.top[0].weight, 1.0);
  EXPECT_GE(m.top[0].weight, m.top[1].weight);
  EXPECT_GT(sum, 0.0);
}

// A world symmetric under the half turn about its centre (x, y, theta) -> (W - x, H - y,
// theta + pi): a scan taken at p is explained equally well at the mirrored pose, so after a
// global start the filter must hold two modes of about equal weight and not claim `localized`.
lt::World symmetric_world() {
  lt::World w;
  w.width = 240;
  w.height = 160;
  w.cells.assign(static_cast<std::size_t>(w.width * w.height), 0);
  const double W = 12.0, H = 8.0;
  auto both = [&](double x0, double y0, double x1, double y1) {
    w.box(x0, y0, x1, y1);
    w.box(W - x1, H - y1, W - x0, H - y0);
  };
  both(0.0, 0.0, 12.0, 0.15);  // outer walls (the pair of each)
  both(0.0, 0.0, 0.15, 8.0);
  both(3.0, 0.0, 3.15, 3.0);  // a wall from the bottom near the left ...
  both(6.0, 2.0, 7.5, 2.3);   // a bar
  both(1.5, 5.5, 2.0, 6.0);   // a pillar
  return w;
}

TEST(LocalizerModes, PointSymmetricWorldGivesTwoModesAndNotLocalized) {
  const lt::World w = symmetric_world();
  pf::ParticleFilterConfig c;
  c.max_particles = 4000;
  c.min_particles = 2000;
  c.seed = 21;
  c.update_min_d = 0.0;
  c.update_max_interval = 0.0;
  c.motion = {0.05, 0.05, 0.05, 0.05, 0.0, 0.0};
  c.measurement.sigma_hit = 0.2;
  c.max_beams = 60;
  c.global_candidates_per_particle = 100;
  c.alpha_slow = 0.0;  // no recovery: the set is only what the scans make it
  c.sensor_reset_ratio = 0.0;
  pf::ParticleFilter f(c, w.view());
  f.init_global();
  std::mt19937_64 rng(5);
  const pf::Pose2 truth{4.5, 1.5, 0.3};
  const pf::Pose2 mirrored{12.0 - truth.x, 8.0 - truth.y, pf::wrap_angle(truth.theta + M_PI)};
  f.add_odometry(1'000'000, truth);
  ASSERT_EQ(f.update(lt::scan_view(lt::simulate_scan(w, truth, rng), 1'000'000)),
            pf::UpdateResult::kUpdated);
  const pf::Estimate& e = f.estimate();
  // After the first update (the candidate search scored on the scan, then weighted by it):
  // the candidates near either pose explain the scan equally, so each mode holds about half.
  // Later updates let the weights drift apart by sampling noise (here 0.72 / 0.28 after one
  // more, 0.96 / 0.04 after four): MCL cannot keep such a split, which is why `localized` also
  // needs the runner-up to be small.
  ASSERT_EQ(e.modes, 2);
  EXPECT_NEAR(e.top_modes[0].weight + e.top_modes[1].weight, 1.0, 0.02);
  EXPECT_GT(e.top_modes[1].weight, 0.35);
  auto near = [](const pf::Pose2& a, const pf::Pose2& b) {
    return std::hypot(a.x - b.x, a.y - b.y) < 0.15 &&
           std::abs(pf::wrap_angle(a.theta - b.theta)) < 0.05;
  };
  const pf::Pose2& a = e.top_modes[0].pose;
  const pf::Pose2& b = e.top_modes[1].pose;
  EXPECT_TRUE((near(a, truth) && near(b, mirrored)) || (near(a, mirrored) && near(b, truth)))
      << "modes (" << a.x << ", " << a.y << ", " << a.theta << ") (" << b.x << ", " << b.y << ", "
      << b.theta << ")";
  EXPECT_FALSE(e.localized);
  EXPECT_FALSE(e.concentrated);  // neither holds 60 %
}

}  // namespace
