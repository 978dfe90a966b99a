// Exact EDT vs a brute-force nearest-obstacle oracle on seeded random grids.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "sextant/particle_filter/distance_transform.hpp"
#include "sextant/particle_filter/measurement_model.hpp"

namespace pf = sextant::particle_filter;

namespace {

float brute_force(const std::vector<std::uint8_t>& obst, int w, int h, int c, int r) {
  float best = std::numeric_limits<float>::infinity();
  for (int rr = 0; rr < h; ++rr) {
    for (int cc = 0; cc < w; ++cc) {
      if (obst[static_cast<std::size_t>(rr * w + cc)]) {
        best = std::min(best, static_cast<float>((cc - c) * (cc - c) + (rr - r) * (rr - r)));
      }
    }
  }
  return best;
}

TEST(LocalizerDistanceTransform, MatchesBruteForceOnRandomGrids) {
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 1 + static_cast<int>(rng() % 40), h = 1 + static_cast<int>(rng() % 40);
    const double density = (trial % 4 == 0) ? 0.002 : 0.05 * (1 + trial % 5);
    std::bernoulli_distribution b(density);
    std::vector<std::uint8_t> obst(static_cast<std::size_t>(w * h));
    for (auto& o : obst) o = b(rng) ? 1 : 0;
    const std::vector<float> d = pf::squared_distance_transform_2d(obst, w, h);
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c) {
        ASSERT_EQ(d[static_cast<std::size_t>(r * w + c)], brute_force(obst, w, h, c, r))
            << "trial " << trial << " cell " << c << "," << r;
      }
    }
  }
}

TEST(LocalizerDistanceTransform, EmptyGridIsInfinite) {
  std::vector<std::uint8_t> obst(30, 0);
  const std::vector<float> d = pf::squared_distance_transform_2d(obst, 6, 5);
  for (float v : d) EXPECT_TRUE(std::isinf(v));
}

TEST(LocalizerDistanceTransform, OneDimensionalMatchesDefinition) {
  // d[q] = min_p (q - p)^2 + f[p] with arbitrary finite f (FH's sampled-function form).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 50.0f);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 1 + trial;
    std::vector<float> f(static_cast<std::size_t>(n)), d(static_cast<std::size_t>(n)),
        z(static_cast<std::size_t>(n) + 1);
    std::vector<int> v(static_cast<std::size_t>(n));
    for (auto& x : f) x = (rng() % 3 == 0) ? std::numeric_limits<float>::infinity() : u(rng);
    pf::distance_transform_1d(f.data(), n, d.data(), v.data(), z.data());
    for (int q = 0; q < n; ++q) {
      float best = std::numeric_limits<float>::infinity();
      for (int p = 0; p < n; ++p)
        best =
            std::min(best, static_cast<float>((q - p) * (q - p)) + f[static_cast<std::size_t>(p)]);
      if (std::isinf(best)) {
        EXPECT_TRUE(std::isinf(d[static_cast<std::size_t>(q)]));
      } else {
        EXPECT_NEAR(d[static_cast<std::size_t>(q)], best, 1e-3f * (1.0f + best))
            << "n " << n << " q " << q;
      }
    }
  }
}

TEST(LocalizerLikelihoodField, TableMatchesMixtureFormulaAndBruteForceDistance) {
  // A 30x20 map at 0.1 m with random obstacles and unknown cells.
  const int w = 30, h = 20;
  std::mt19937_64 rng(3);
  std::vector<std::int8_t> cells(static_cast<std::size_t>(w * h));
  std::vector<std::uint8_t> obst(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const auto k = rng() % 20;
    cells[i] = k == 0 ? std::int8_t{100} : (k == 1 ? std::int8_t{-1} : std::int8_t{0});
    obst[i] = cells[i] >= 65;
  }
  pf::MeasurementModelConfig cfg;
  const pf::MeasurementModel model(cfg, {w, h, 0.1, -1.0, 2.0, cells.data()});
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const double d = std::sqrt(brute_force(obst, w, h, c, r)) * 0.1;
      ASSERT_NEAR(model.distance_at(c, r), d, 1e-5);
      const double dc = std::min(d, cfg.max_distance);
      const double p = cfg.z_hit * std::exp(-0.5 * dc * dc / (cfg.sigma_hit * cfg.sigma_hit)) /
                           (std::sqrt(2.0 * M_PI) * cfg.sigma_hit) +
                       cfg.z_rand / cfg.z_range;
      ASSERT_NEAR(model.log_hit_at(c, r), std::log(p), 1e-5);
    }
  }
  // Free cells: exactly the cells with 0 <= value < free_threshold.
  std::size_t free = 0;
  for (auto v : cells) free += (v >= 0 && v < cfg.free_threshold) ? 1 : 0;
  EXPECT_EQ(model.free_cells().size(), free);
}

TEST(LocalizerLikelihoodField, BeamScoresSumTableEntriesAtEndpoints) {
  const int w = 40, h = 40;
  std::vector<std::int8_t> cells(static_cast<std::size_t>(w * h), 0);
  for (int c = 0; c < w; ++c)
    cells[static_cast<std::size_t>(30 * w + c)] = 100;  // a wall at row 30
  pf::MeasurementModelConfig cfg;
  const pf::MeasurementModel model(cfg, {w, h, 0.1, 0.0, 0.0, cells.data()});
  const std::vector<pf::BeamEndpoint> beams{
      {1.0f, 0.0f}, {0.0f, 1.0f}, {-0.5f, 0.3f}, {30.0f, 0.0f}};
  const std::vector<double> x{1.05, 2.0}, y{2.05, 1.0}, th{M_PI / 2, 0.3};
  std::vector<double> out(2);
  model.log_likelihood(x, y, th, beams, 0.0f, 0.0f, out);
  for (std::size_t i = 0; i < 2; ++i) {
    double expect = 0.0;
    for (const auto& b : beams) {
      const double px = x[i] + std::cos(th[i]) * b.x - std::sin(th[i]) * b.y;
      const double py = y[i] + std::sin(th[i]) * b.x + std::cos(th[i]) * b.y;
      const int c = static_cast<int>(std::floor(px / 0.1)),
                r = static_cast<int>(std::floor(py / 0.1));
      expect +=
          (c >= 0 && r >= 0 && c < w && r < h) ? model.log_hit_at(c, r) : model.log_p_outside();
    }
    EXPECT_NEAR(out[i], expect,
                4 * 0.5 / pf::MeasurementModel::kLogScale + 1e-6);  // fixed-point rounding per beam
  }
}

TEST(LocalizerMapCorrelation, TruePoseScoresHigherThanOffsetPoses) {
  const int w = 100, h = 100;
  std::vector<std::int8_t> cells(static_cast<std::size_t>(w * h), 0);
  for (int i = 0; i < w; ++i) {
    cells[static_cast<std::size_t>(i)] = 100;                // y = 0 wall
    cells[static_cast<std::size_t>(i * w)] = 100;            // x = 0 wall
    cells[static_cast<std::size_t>((h - 1) * w + i)] = 100;  // y = 9.9 wall
  }
  pf::MeasurementModelConfig cfg;
  cfg.kind = pf::MeasurementModelKind::kMapCorrelation;
  const pf::MeasurementModel model(cfg, {w, h, 0.1, 0.0, 0.0, cells.data()});
  // Robot at (5, 5, 0): beams to the three walls (right half is open: no beam there).
  std::vector<pf::BeamEndpoint> beams;
  for (double yy = -4.9; yy <= 4.9; yy += 0.5) beams.push_back({-4.95f, static_cast<float>(yy)});
  for (double xx = -4.5; xx <= 4.5; xx += 0.5) {
    beams.push_back({static_cast<float>(xx), -4.95f});
    beams.push_back({static_cast<float>(xx), 4.95f});
  }
  const std::vector<double> x{5.0, 5.4, 5.0, 5.0}, y{5.0, 5.0, 5.3, 5.0}, th{0.0, 0.0, 0.0, 0.1};
  std::vector<double> out(4);
  model.log_likelihood(x, y, th, beams, 0.0f, 0.0f, out);
  for (std::size_t i = 1; i < 4; ++i) EXPECT_GT(out[0], out[i]) << "offset pose " << i;
}

}  // namespace
