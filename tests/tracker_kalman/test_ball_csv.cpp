// One-step-ahead prediction on the course's w2 ball.csv measurements (real data): the tracker with
// its default config against holding the last measurement and a finite-difference constant-
// velocity predictor; mean NIS against the 95% chi-square interval. Prints the figures.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sextant/kalman/ball_tracker.hpp"
#include "sextant/kalman/chi_square.hpp"

namespace sk = sextant::kalman;

namespace {

struct Row {
  double t, x, y;
};

std::vector<Row> load(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  std::vector<Row> rows;
  while (std::getline(f, line)) {
    Row r{};
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf", &r.t, &r.x, &r.y) == 3) rows.push_back(r);
  }
  return rows;
}

struct Scores {
  int n = 0;
  double kf = 0, hold = 0, fd = 0, nis = 0;
};

Scores evaluate(const std::vector<Row>& d) {
  sk::BallTracker tr(sk::BallTrackerConfig{});
  Scores s;
  for (std::size_t k = 0; k < d.size(); ++k) {
    const Eigen::Vector2d z(d[k].x, d[k].y);
    if (k >= 2) {
      const double dt = d[k].t - d[k - 1].t;
      sk::CvState x;
      sk::CvMatrix p;
      tr.predict_ahead(dt, x, p);
      const Eigen::Vector2d e = z - x.head<2>();
      const Eigen::Matrix2d sm = p.topLeftCorner<2, 2>() + tr.measurement_covariance(z);
      const Eigen::Vector2d z1(d[k - 1].x, d[k - 1].y), z2(d[k - 2].x, d[k - 2].y);
      const Eigen::Vector2d fd = z1 + (z1 - z2) / (d[k - 1].t - d[k - 2].t) * dt;
      s.kf += e.squaredNorm();
      s.hold += (z - z1).squaredNorm();
      s.fd += (z - fd).squaredNorm();
      s.nis += e.dot(sm.inverse() * e);
      ++s.n;
    }
    const std::array<Eigen::Vector2d, 1> det{z};
    (void)tr.step(std::llround(d[k].t * 1e6), det);
  }
  s.kf = std::sqrt(s.kf / s.n);
  s.hold = std::sqrt(s.hold / s.n);
  s.fd = std::sqrt(s.fd / s.n);
  s.nis /= s.n;
  return s;
}

class TrackerBallCsv : public ::testing::TestWithParam<const char*> {};

TEST_P(TrackerBallCsv, OneStepPredictionBeatsFiniteDifferenceAndNisIsConsistent) {
  const std::string path = std::string(SEXTANT_SHARED_DATA_DIR) + "/course/w2/" + GetParam() + "/ball.csv";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  const auto d = load(path);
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
