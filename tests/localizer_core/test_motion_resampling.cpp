// Motion-model sample moments vs the analytic model (table 5.6), systematic resampling vs
// hand-computed indices, KLD count vs the chi-square quantile, odometry interpolation.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "sextant/particle_filter/bin_table.hpp"
#include "sextant/particle_filter/motion_model.hpp"
#include "sextant/particle_filter/odometry_buffer.hpp"
#include "sextant/particle_filter/systematic_resampling.hpp"

namespace pf = sextant::particle_filter;

namespace {

TEST(LocalizerMotionModel, DecomposeAndApplyRoundTrip) {
  const pf::Pose2 from{1.0, 2.0, 0.3};
  const pf::Pose2 to = pf::compose(from, {0.8, 0.3, 0.4});
  const pf::OdometryDelta d = pf::decompose_odometry(from, to);
  EXPECT_NEAR(d.trans, std::hypot(0.8, 0.3), 1e-12);
  EXPECT_NEAR(d.rot1, std::atan2(0.3, 0.8), 1e-12);
  EXPECT_NEAR(d.rot1 + d.rot2, 0.4, 1e-12);
  const pf::Pose2 back = pf::apply_odometry_delta(from, d);
  EXPECT_NEAR(back.x, to.x, 1e-12);
  EXPECT_NEAR(back.y, to.y, 1e-12);
  EXPECT_NEAR(back.theta, to.theta, 1e-12);
}

// 200,000 draws; error(normal, rng) gives one draw's (rot1, trans, rot2) deviation from the
// commanded increment. Means within 5 sigma of 0; sample variances (relative std sqrt(2/n) ~
// 0.32 %) within 2 % (> 6 sigma) of expect_var.
template <class Error>
void expect_sampled_moments(std::uint64_t seed, const std::array<double, 3>& expect_var,
                            Error&& error) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int n = 200000;
  double m[3] = {0, 0, 0}, s[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const std::array<double, 3> e = error(normal, rng);
    for (int k = 0; k < 3; ++k) {
      m[k] += e[k];
      s[k] += e[k] * e[k];
    }
  }
  for (int k = 0; k < 3; ++k) {
    const double mean = m[k] / n;
    EXPECT_NEAR(mean, 0.0, 5.0 * std::sqrt(expect_var[k] / n)) << "component " << k;
    EXPECT_NEAR((s[k] / n - mean * mean) / expect_var[k], 1.0, 0.02) << "component " << k;
  }
}

TEST(LocalizerMotionModel, SampleMomentsMatchTable56) {
  // Small translation noise keeps the sampled translation positive (a negative one would flip
  // rot1 by pi in the decomposition used to read the samples back).
  const pf::OdometryMotionNoise noise{0.1, 0.05, 0.02, 0.02, 0.0, 0.0};  // floors off: the textbook
  const pf::Pose2 from{1.0, 2.0, 0.3};
  const pf::Pose2 to = pf::compose(from, {0.8, 0.3, 0.4});
  const pf::OdometryDelta d = pf::decompose_odometry(from, to);
  // Table 5.6 variances, written out here independently of odometry_delta_variance().
  const double t2 = d.trans * d.trans;
  const double v_rot1 = 0.1 * d.rot1 * d.rot1 + 0.05 * t2;
  const double v_trans = 0.02 * t2 + 0.02 * (d.rot1 * d.rot1 + d.rot2 * d.rot2);
  const double v_rot2 = 0.1 * d.rot2 * d.rot2 + 0.05 * t2;
  const pf::OdometryDeltaVariance var = pf::odometry_delta_variance(d, noise);
  EXPECT_NEAR(var.rot1, v_rot1, 1e-15);
  EXPECT_NEAR(var.trans, v_trans, 1e-15);
  EXPECT_NEAR(var.rot2, v_rot2, 1e-15);

  expect_sampled_moments(11, {v_rot1, v_trans, v_rot2}, [&](auto& normal, auto& rng) {
    const pf::Pose2 p =
        pf::apply_odometry_delta(from, pf::sample_odometry_delta(d, var, normal, rng));
    // Recover the perturbed (rot1, trans, rot2) from the sampled pose: the decomposition is
    // invertible.
    const pf::OdometryDelta r = pf::decompose_odometry(from, p);
    return std::array<double, 3>{r.rot1 - d.rot1, r.trans - d.trans,
                                 pf::wrap_angle(r.rot2 - d.rot2)};
  });
}

TEST(LocalizerMotionModel, NoMotionNoNoise) {
  const pf::OdometryDelta d = pf::decompose_odometry({1, 1, 1}, {1, 1, 1});
  const pf::OdometryDeltaVariance v =
      pf::odometry_delta_variance(d, {0.1, 0.1, 0.1, 0.1, 0.0, 0.0});
  EXPECT_EQ(v.rot1, 0.0);
  EXPECT_EQ(v.trans, 0.0);
  EXPECT_EQ(v.rot2, 0.0);
  // With the floors (the defaults) a still robot gets exactly the floor variances.
  const pf::OdometryMotionNoise defaults;
  const pf::OdometryDeltaVariance f = pf::odometry_delta_variance(d, defaults);
  EXPECT_EQ(f.rot1, 0.0);
  EXPECT_DOUBLE_EQ(f.trans, defaults.min_translation_std * defaults.min_translation_std);
  EXPECT_DOUBLE_EQ(f.rot2, defaults.min_rotation_std * defaults.min_rotation_std);
}

TEST(LocalizerMotionModel, FloorsAddToTable56Variances) {
  // Sampled moments with the floors: table 5.6 plus floor^2 on trans and rot2 (rot1 unchanged).
  const pf::OdometryMotionNoise noise{0.1, 0.05, 0.02, 0.02, 0.03, 0.02};
  const pf::Pose2 from{-1.0, 0.5, -2.0};
  const pf::Pose2 to = pf::compose(from, {0.3, -0.1, -0.2});
  const pf::OdometryDelta d = pf::decompose_odometry(from, to);
  const double t2 = d.trans * d.trans;
  const double v_rot1 = 0.1 * d.rot1 * d.rot1 + 0.05 * t2;
  const double v_trans = 0.02 * t2 + 0.02 * (d.rot1 * d.rot1 + d.rot2 * d.rot2) + 0.02 * 0.02;
  const double v_rot2 = 0.1 * d.rot2 * d.rot2 + 0.05 * t2 + 0.03 * 0.03;
  const pf::OdometryDeltaVariance var = pf::odometry_delta_variance(d, noise);
  EXPECT_NEAR(var.rot1, v_rot1, 1e-15);
  EXPECT_NEAR(var.trans, v_trans, 1e-15);
  EXPECT_NEAR(var.rot2, v_rot2, 1e-15);
  expect_sampled_moments(12, {v_rot1, v_trans, v_rot2}, [&](auto& normal, auto& rng) {
    // Moments of the sampled increment itself (the translation can come out negative, which
    // the pose round trip of SampleMomentsMatchTable56 would misread).
    const pf::OdometryDelta r = pf::sample_odometry_delta(d, var, normal, rng);
    return std::array<double, 3>{r.rot1 - d.rot1, r.trans - d.trans, r.rot2 - d.rot2};
  });
}

TEST(LocalizerSystematicResampling, HandComputedIndices) {
  // Pointers (u0 + m) / M against cumulative weights, table 4.4.
  {
    const std::vector<double> w{0.1, 0.2, 0.3, 0.4};  // cumulative 0.1 0.3 0.6 1.0
    std::vector<std::size_t> out(4);
    ASSERT_TRUE(pf::systematic_resample(w, 0.5, out));  // pointers 0.125 0.375 0.625 0.875
    EXPECT_EQ(out, (std::vector<std::size_t>{1, 2, 3, 3}));
  }
  {
    const std::vector<double> w{2, 0, 0, 6, 2};  // unnormalised; cumulative 2 2 2 8 10
    std::vector<std::size_t> out(5);
    ASSERT_TRUE(pf::systematic_resample(w, 0.99, out));  // pointers 1.98 3.98 5.98 7.98 9.98
    EXPECT_EQ(out, (std::vector<std::size_t>{0, 3, 3, 3, 4}));
  }
  {
    const std::vector<double> w{1, 1, 1};
    std::vector<std::size_t> out(6);  // upsampling: each twice
    ASSERT_TRUE(pf::systematic_resample(w, 0.3, out));
    EXPECT_EQ(out, (std::vector<std::size_t>{0, 0, 1, 1, 2, 2}));
  }
}

TEST(LocalizerSystematicResampling, CopiesAreFloorOrCeilOfExpected) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const std::size_t n = 1 + rng() % 50, m = 1 + rng() % 200;
    std::vector<double> w(n);
    double sum = 0;
    for (auto& x : w) sum += (x = u(rng) * u(rng));
    std::vector<std::size_t> out(m);
    ASSERT_TRUE(pf::systematic_resample(w, u(rng), out));
    std::vector<std::size_t> count(n, 0);
    for (std::size_t i : out) ++count.at(i);
    for (std::size_t i = 0; i < n; ++i) {
      const double expect = static_cast<double>(m) * w[i] / sum;
      EXPECT_GE(static_cast<double>(count[i]), std::floor(expect) - 1e-9) << trial;
      EXPECT_LE(static_cast<double>(count[i]), std::ceil(expect) + 1e-9) << trial;
    }
  }
}

TEST(LocalizerSystematicResampling, RejectsZeroAndNonFiniteWeights) {
  std::vector<std::size_t> out(3, 77);
  EXPECT_FALSE(pf::systematic_resample(std::vector<double>{0, 0, 0}, 0.5, out));
  EXPECT_FALSE(pf::systematic_resample(std::vector<double>{1, NAN, 1}, 0.5, out));
  EXPECT_EQ(out, (std::vector<std::size_t>{77, 77, 77}));
}

TEST(LocalizerBinTable, InsertFindClear) {
  pf::BinTable t(4);
  EXPECT_EQ(t.insert(pf::BinTable::pack(1, 2, 3)), 0);
  EXPECT_EQ(t.insert(pf::BinTable::pack(-1, 2, 3)), 1);
  EXPECT_EQ(t.insert(pf::BinTable::pack(1, 2, 3)), 0);
  EXPECT_EQ(t.find(pf::BinTable::pack(-1, 2, 3)), 1);
  EXPECT_EQ(t.find(pf::BinTable::pack(0, 0, 0)), -1);
  EXPECT_EQ(t.insert(pf::BinTable::pack(5, 5, 5)), 2);
  EXPECT_EQ(t.insert(pf::BinTable::pack(6, 5, 5)), 3);
  EXPECT_EQ(t.insert(pf::BinTable::pack(7, 5, 5)), -1);  // full
  EXPECT_EQ(t.size(), 4u);
  t.clear();
  EXPECT_EQ(t.size(), 0u);
  EXPECT_EQ(t.find(pf::BinTable::pack(1, 2, 3)), -1);
}

TEST(LocalizerOdometryBuffer, InterpolatesHoldsAndRejects) {
  pf::OdometryBuffer b(3);
  b.push(100, {0, 0, 3.0});
  b.push(200, {1, 2, -3.0});  // heading crosses +-pi: shorter arc
  auto mid = b.at(150, 0);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->x, 0.5, 1e-12);
  EXPECT_NEAR(mid->y, 1.0, 1e-12);
  EXPECT_NEAR(std::abs(mid->theta), M_PI, 1e-9);
  EXPECT_FALSE(b.at(50, 0));    // before the oldest
  EXPECT_FALSE(b.at(300, 50));  // too far after the newest
  ASSERT_TRUE(b.at(240, 50));   // held
  EXPECT_EQ(b.at(240, 50)->x, 1.0);
  b.push(300, {2, 2, 0});
  b.push(400, {3, 2, 0});  // overwrites t=100
  EXPECT_FALSE(b.at(150, 0));
  EXPECT_NEAR(b.at(350, 0)->x, 2.5, 1e-12);
}

}  // namespace
