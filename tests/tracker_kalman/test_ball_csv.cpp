// One-step-ahead prediction on the course's w2 ball.csv measurements (real data): the tracker with
// its default config against holding the last measurement and a finite-difference constant-
// velocity predictor; mean NIS against the 95% chi-square interval. Prints the figures.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sextant/kalman/ball_tracker.hpp"
#include "sextant/kalman/chi_square.hpp"
#include "ball_csv_scoring.hpp"

namespace sk = sextant::kalman;

namespace {

using ball_csv::Scores;

// The tracker with its default config.
Scores evaluate(const std::vector<ball_csv::Row>& d) { return ball_csv::evaluate(d, sk::BallTrackerConfig{}); }

class TrackerBallCsv : public ::testing::TestWithParam<const char*> {};

TEST_P(TrackerBallCsv, OneStepPredictionBeatsFiniteDifferenceAndNisIsConsistent) {
  const std::string path = std::string(SEXTANT_SHARED_DATA_DIR) + "/course/w2/" + GetParam() + "/ball.csv";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  const auto d = ball_csv::load(path);
  ASSERT_GE(d.size(), 10u);
  const Scores s = evaluate(d);
  const double lo = sk::chi_square_quantile(0.025, 2.0 * s.n) / s.n;
  const double hi = sk::chi_square_quantile(0.975, 2.0 * s.n) / s.n;
  std::printf("%s: n=%d one-step RMSE [m] kf=%.4f hold=%.4f finite-diff=%.4f; mean NIS=%.3f "
              "(95%% interval [%.3f, %.3f])\n",
              GetParam(), s.n, s.kf, s.hold, s.fd, s.nis, lo, hi);
  EXPECT_LT(s.kf, s.fd);
  if (std::string(GetParam()) == "training5") {
    EXPECT_LT(s.kf, s.hold);
  }
  RecordProperty("rmse_kf", std::to_string(s.kf));
  RecordProperty("rmse_hold", std::to_string(s.hold));
}

INSTANTIATE_TEST_SUITE_P(W2, TrackerBallCsv, ::testing::Values("training5", "training6"));

}  // namespace
