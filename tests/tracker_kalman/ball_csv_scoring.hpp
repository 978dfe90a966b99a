#pragma once
// One-step-ahead prediction scoring on the course's w2 ball.csv files (t_unix_s,x_m,y_m), shared
// by test_ball_csv.cpp and test_ball_csv_heldout.cpp: the tracker's prediction against holding
// the last measurement and a finite-difference constant-velocity predictor, from step 2 on, with
// S = H P H^T + R(z) for the NIS and the innovation log-likelihood.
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
  int n = 0;
  double kf = 0, hold = 0, fd = 0, nis = 0, nll = 0;  // RMSEs [m], mean NIS, mean -log-likelihood
};

inline Scores evaluate(const std::vector<Row>& d, const sk::BallTrackerConfig& cfg) {
  sk::BallTracker tr(cfg);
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
      const double det = sm(0, 0) * sm(1, 1) - sm(0, 1) * sm(1, 0);
      const Eigen::Matrix2d si = (Eigen::Matrix2d() << sm(1, 1), -sm(0, 1), -sm(1, 0), sm(0, 0)).finished() / det;
      const Eigen::Vector2d z1(d[k - 1].x, d[k - 1].y), z2(d[k - 2].x, d[k - 2].y);
      const Eigen::Vector2d fd = z1 + (z1 - z2) / (d[k - 1].t - d[k - 2].t) * dt;
      const double nis = e.dot(si * e);
      s.kf += e.squaredNorm();
      s.hold += (z - z1).squaredNorm();
      s.fd += (z - fd).squaredNorm();
      s.nis += nis;
      s.nll += 0.5 * (std::log(det) + nis) + std::log(2 * M_PI);
      ++s.n;
    }
    const std::array<Eigen::Vector2d, 1> det{z};
    (void)tr.step(std::llround(d[k].t * 1e6), det);
  }
  s.kf = std::sqrt(s.kf / s.n);
  s.hold = std::sqrt(s.hold / s.n);
  s.fd = std::sqrt(s.fd / s.n);
  s.nis /= s.n;
  s.nll /= s.n;
  return s;
}

}  // namespace ball_csv
