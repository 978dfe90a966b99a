#pragma once
// One-step-ahead prediction scoring on the course's w2 ball.csv files (t_unix_s,x_m,y_m), shared
// by test_ball_csv.cpp and test_ball_csv_heldout.cpp: the tracker's one-step predictive
// distribution (BallTracker::predict_measurement, taken before the row is given to the tracker)
// against holding the last measurement and a finite-difference constant-velocity predictor.
// Every row from the third on is scored (n = rows - 2), whether the tracker then gates it, skips
// it as stale or uses it: the RMSE is over every one-step prediction.
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "sextant/kalman/ball_tracker.hpp"

namespace ball_csv {

namespace sk = sextant::kalman;

struct Row {
  double t, x, y;
};

inline std::vector<Row> load(const std::string& path) {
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
  int n = 0;         // scored one-step predictions
  int no_track = 0;  // of which the tracker had no track (predicted from its last state)
  double kf = 0, hold = 0, fd = 0;  // RMSEs [m]
  double nis = 0;                   // mean NIS of the moment-matched predictive Gaussian
  double nll = 0;  // total negative log predictive likelihood (the IMM's mixture density)
};

inline Scores evaluate(const std::vector<Row>& d, const sk::BallTrackerConfig& cfg) {
  sk::BallTracker tr(cfg);
  Scores s;
  for (std::size_t k = 0; k < d.size(); ++k) {
    const Eigen::Vector2d z(d[k].x, d[k].y);
    const std::int64_t utime = std::llround(d[k].t * 1e6);
    if (k >= 2) {
      const sk::MeasurementPrediction pm = tr.predict_measurement(utime);
      if (pm.modes == 0) ++s.no_track;
      const double dt = d[k].t - d[k - 1].t;
      const Eigen::Vector2d z1(d[k - 1].x, d[k - 1].y), z2(d[k - 2].x, d[k - 2].y);
      const Eigen::Vector2d fd = z1 + (z1 - z2) / (d[k - 1].t - d[k - 2].t) * dt;
      s.kf += (z - pm.mean).squaredNorm();
      s.hold += (z - z1).squaredNorm();
      s.fd += (z - fd).squaredNorm();
      s.nis += pm.nis(z);
      s.nll -= pm.log_likelihood(z);
      ++s.n;
    }
    const std::array<Eigen::Vector2d, 1> det{z};
    (void)tr.step(utime, det);
  }
  s.kf = std::sqrt(s.kf / s.n);
  s.hold = std::sqrt(s.hold / s.n);
  s.fd = std::sqrt(s.fd / s.n);
  s.nis /= s.n;
  return s;
}

// The 95% interval of the mean of n chi2(2) NIS values: chi2(2n) quantiles / n.
inline std::array<double, 2> nis_interval(int n) {
  return {sk::chi_square_quantile(0.025, 2.0 * n) / n, sk::chi_square_quantile(0.975, 2.0 * n) / n};
}

inline std::string path_of(const char* name) {
  return std::string(SEXTANT_SHARED_DATA_DIR) + "/course/w2/" + name + "/ball.csv";
}

}  // namespace ball_csv
