// One-step-ahead prediction on the course's w2 ball.csv measurements (real data), the tracker
// criterion: with w2_ball_csv_config() (a two-mode IMM whose ten parameters are the maximum
// innovation-likelihood fit pooled over training5 + training6, each file's mean log-likelihood
// weighted equally), the one-step RMSE beats holding the last measurement and a finite-difference
// constant-velocity predictor on both files, and the mean NIS lies in its 95% chi-square interval.
// Every row from the third on is scored (ball_csv_scoring.hpp). Also: the configuration is a
// local optimum of that pooled likelihood (not hand-tuned), and the single-filter defaults'
// figures for comparison. Prints the figures. Fits on one file scored on the other:
// test_ball_csv_heldout.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "ball_csv_fit.hpp"
#include "ball_csv_scoring.hpp"
#include "w2_ball_csv_config.hpp"

namespace sk = sextant::kalman;

namespace {

using ball_csv::Scores;

class TrackerBallCsv : public ::testing::TestWithParam<const char*> {};

TEST_P(TrackerBallCsv, W2ConfigBeatsHoldAndFiniteDifferenceWithConsistentNis) {
  const std::string path = ball_csv::path_of(GetParam());
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  const auto d = ball_csv::load(path);
  ASSERT_GE(d.size(), 10u);
  const Scores s = ball_csv::evaluate(d, sk::w2_ball_csv_config());
  const auto [lo, hi] = ball_csv::nis_interval(s.n);
  std::printf(
      "w2_ball_csv_config (IMM, fitted on training5+training6) on %s: n=%d one-step RMSE [m] "
      "kf=%.4f "
      "hold=%.4f finite-diff=%.4f; mean NIS=%.3f (95%% interval [%.3f, %.3f]); no-track steps %d\n",
      GetParam(), s.n, s.kf, s.hold, s.fd, s.nis, lo, hi, s.no_track);
  EXPECT_EQ(s.n, static_cast<int>(d.size()) - 2);  // every one-step prediction is scored
  EXPECT_EQ(s.no_track, 0);
  EXPECT_LT(s.kf, s.hold);
  EXPECT_LT(s.kf, s.fd);
  EXPECT_GE(s.nis, lo);
  EXPECT_LE(s.nis, hi);
  RecordProperty("rmse_kf", std::to_string(s.kf));
  RecordProperty("rmse_hold", std::to_string(s.hold));
  RecordProperty("mean_nis", std::to_string(s.nis));
}

TEST_P(TrackerBallCsv, SingleFilterDefaultsForComparison) {
  const std::string path = ball_csv::path_of(GetParam());
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  const auto d = ball_csv::load(path);
  const Scores s = ball_csv::evaluate(d, sk::BallTrackerConfig{});
  const auto [lo, hi] = ball_csv::nis_interval(s.n);
  std::printf(
      "single CV filter, BallTrackerConfig{} on %s: n=%d RMSE kf=%.4f hold=%.4f finite-diff=%.4f; "
      "mean "
      "NIS=%.3f (95%% interval [%.3f, %.3f])\n",
      GetParam(), s.n, s.kf, s.hold, s.fd, s.nis, lo, hi);
  // What the single filter achieves (core/kalman/README.md's table): it beats finite
  // differences on both files and holding on training5 only (training6: 0.038 vs 0.0345 m).
  EXPECT_LT(s.kf, s.fd);
  if (std::string(GetParam()) == "training5") {
    EXPECT_LT(s.kf, s.hold);
  }
}

INSTANTIATE_TEST_SUITE_P(W2, TrackerBallCsv, ::testing::Values("training5", "training6"));

// The configuration's parameters are a local maximum of the pooled, per-file-averaged innovation
// log-likelihood: scaling any one of them by 1.2 or 1/1.2 does not improve it.
TEST(TrackerBallCsvFit, W2ConfigIsALocalLikelihoodOptimum) {
  for (const char* f : {"training5", "training6"})
    if (!std::filesystem::exists(ball_csv::path_of(f)))
      GTEST_SKIP() << "missing " << ball_csv::path_of(f);
  const auto d5 = ball_csv::load(ball_csv::path_of("training5"));
  const auto d6 = ball_csv::load(ball_csv::path_of("training6"));
  const ball_csv::Objective obj{{&d5, &d6}, {1.0 / (d5.size() - 2), 1.0 / (d6.size() - 2)}};
  const ball_csv::LogParams at = ball_csv::log_params_of(sk::w2_ball_csv_config());
  const double best = obj(at);
  std::printf(
      "pooled objective (mean -log-likelihood per file, summed) at w2_ball_csv_config: %.5f\n",
      best);
  for (int i = 0; i < ball_csv::kParams; ++i)
    for (double s : {std::log(1.2), -std::log(1.2)}) {
      ball_csv::LogParams p = at;
      p[i] += s;
      // 1e-6: the quiet-mode PSD sits at 1e-9 where the likelihood is flat (constant velocity).
      EXPECT_GE(obj(p), best - 1e-6) << ball_csv::param_name(i) << " scaled by " << std::exp(s);
    }
}

}  // namespace
