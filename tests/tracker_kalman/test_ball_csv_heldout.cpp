// Re-runs the maximum innovation-likelihood fit (ball_csv_fit.hpp: ten IMM parameters,
// Nelder-Mead from a fixed round start) on the course's w2 ball.csv files and scores it:
//   - pooled, each file's mean log-likelihood weighted equally: must reproduce
//     w2_ball_csv_config() (its defaults come from this fit);
//   - pooled by total log-likelihood (training6's 89 steps outweigh training5's 21): reported;
//   - fitted on one file, scored on the other (held out): reported; asserted where it holds.
// Prints every figure (the ones core/kalman/README.md reports).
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

using ball_csv::Row;
using ball_csv::Scores;

struct Verdict {
  Scores s;
  double lo, hi;
  [[nodiscard]] bool meets() const {
    return s.kf < s.hold && s.kf < s.fd && s.nis >= lo && s.nis <= hi;
  }
};

Verdict score(const std::vector<Row>& d, const sk::BallTrackerConfig& c) {
  Verdict v{ball_csv::evaluate(d, c), 0, 0};
  const auto iv = ball_csv::nis_interval(v.s.n);
  v.lo = iv[0];
  v.hi = iv[1];
  return v;
}

void print(const char* fit, const char* file, const Verdict& v) {
  std::printf(
      "  fit %-28s scored on %s: n=%d RMSE kf=%.4f hold=%.4f finite-diff=%.4f; mean NIS=%.3f "
      "([%.3f, %.3f]) -> %s\n",
      fit, file, v.s.n, v.s.kf, v.s.hold, v.s.fd, v.s.nis, v.lo, v.hi,
      v.meets() ? "meets" : "does NOT meet");
}

void print_config(const char* fit, const sk::BallTrackerConfig& c) {
  std::printf("fit %s:", fit);
  sk::BallTrackerConfig m = c;
  for (int i = 0; i < ball_csv::kParams; ++i)
    std::printf(" %s=%.4g", ball_csv::param_name(i), *ball_csv::param_field(m, i));
  std::printf("\n");
}

class TrackerBallCsvHeldOut : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* f : {"training5", "training6"})
      if (!std::filesystem::exists(ball_csv::path_of(f)))
        GTEST_SKIP() << "missing " << ball_csv::path_of(f);
    d5 = ball_csv::load(ball_csv::path_of("training5"));
    d6 = ball_csv::load(ball_csv::path_of("training6"));
    ASSERT_EQ(d5.size(), 23u);
    ASSERT_EQ(d6.size(), 91u);
  }
  std::vector<Row> d5, d6;
};

TEST_F(TrackerBallCsvHeldOut, PooledFitReproducesTheW2Config) {
  const ball_csv::Objective eq{{&d5, &d6}, {1.0 / (d5.size() - 2), 1.0 / (d6.size() - 2)}};
  const sk::BallTrackerConfig fitted = ball_csv::fit(eq);
  print_config("pooled (per-file mean)", fitted);
  const double at_config = eq(ball_csv::log_params_of(sk::w2_ball_csv_config()));
  const double at_fit = eq(ball_csv::log_params_of(fitted));
  std::printf("  objective: fit %.5f, w2_ball_csv_config %.5f\n", at_fit, at_config);
  // The configuration is the fit rounded to 4 significant digits.
  EXPECT_NEAR(at_config, at_fit, 1e-3);
  const Verdict v5 = score(d5, fitted), v6 = score(d6, fitted);
  print("pooled (per-file mean)", "training5", v5);
  print("pooled (per-file mean)", "training6", v6);
  EXPECT_TRUE(v5.meets());
  EXPECT_TRUE(v6.meets());
}

TEST_F(TrackerBallCsvHeldOut, PooledByTotalLikelihoodIsReported) {
  const ball_csv::Objective tot{{&d5, &d6}, {1.0, 1.0}};
  const sk::BallTrackerConfig fitted = ball_csv::fit(tot);
  print_config("pooled (total)", fitted);
  const Verdict v5 = score(d5, fitted), v6 = score(d6, fitted);
  print("pooled (total)", "training5", v5);
  print("pooled (total)", "training6", v6);
  // Weighted by steps the fit follows training6 (89 of 110 steps) and training5's mean NIS falls
  // just under its interval (1.18 < 1.24): the RMSE criteria still hold on both.
  EXPECT_LT(v5.s.kf, v5.s.hold);
  EXPECT_LT(v5.s.kf, v5.s.fd);
  EXPECT_TRUE(v6.meets());
}

TEST_F(TrackerBallCsvHeldOut, FittedOnOneFileScoredOnTheOther) {
  const sk::BallTrackerConfig on6 = ball_csv::fit(ball_csv::Objective{{&d6}, {1.0}});
  const sk::BallTrackerConfig on5 = ball_csv::fit(ball_csv::Objective{{&d5}, {1.0}});
  print_config("training6", on6);
  print("training6", "training5 (held out)", score(d5, on6));
  print("training6", "training6 (in sample)", score(d6, on6));
  print_config("training5", on5);
  print("training5", "training6 (held out)", score(d6, on5));
  print("training5", "training5 (in sample)", score(d5, on5));
  // Fitted on training6 (kick, position steps, stale rows, gap), training5 held out meets all
  // three criteria.
  EXPECT_TRUE(score(d5, on6).meets());
  // Fitted on training5 (a smooth 0.7 s roll at 0.5-1.1 m: no kick, no step, no range beyond
  // 1.15 m), training6 is not predicted: its manoeuvres and 1.2-1.8 m noise are unseen. Reported:
  // RMSE ~0.036 vs hold 0.0345 m, mean NIS ~4.6.
  const Verdict v = score(d6, on5);
  EXPECT_TRUE(std::isfinite(v.s.kf) && std::isfinite(v.s.nis));
  EXPECT_LT(v.s.kf, v.s.fd);
}

}  // namespace
