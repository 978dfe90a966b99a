// Held-out one-step-ahead prediction on the course's w2 ball.csv measurements: the tracker's
// three noise parameters (process_noise, measurement_sigma, measurement_sigma_range_coeff) are
// fitted on one file by maximum innovation likelihood over a log grid, then scored on the other
// file against holding the last measurement and a finite-difference constant-velocity predictor,
// with the mean NIS against its 95% chi-square interval. Prints the figures (they are the ones
// the tracker's README reports); asserts only what holds on this data (see the comments).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <limits>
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
  double kf = 0, hold = 0, fd = 0, nis = 0, nll = 0;  // RMSEs [m], mean NIS, mean -log-likelihood
};

// Same protocol as test_ball_csv.cpp: predictions from step 2 on, S = H P H^T + R(z).
Scores evaluate(const std::vector<Row>& d, const sk::BallTrackerConfig& cfg) {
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

// The grid of noise parameters both searches below use.
template <class F>
void for_each_config(F&& f) {
  for (int iq = 0; iq <= 32; ++iq)
    for (int is = 0; is <= 20; ++is)
      for (double c : {0.0, 2.0, 5.0, 10.0, 14.0, 20.0}) {
        sk::BallTrackerConfig cfg;
        cfg.process_noise = std::pow(10.0, -2.0 + 0.125 * iq);
        cfg.measurement_sigma = std::pow(10.0, -3.5 + 0.125 * is);
        cfg.measurement_sigma_range_coeff = c;
        f(cfg);
      }
}

// The grid point of smallest one-step RMSE on d (fitting for the score itself, not likelihood).
sk::BallTrackerConfig fit_rmse(const std::vector<Row>& d) {
  double best = std::numeric_limits<double>::infinity();
  sk::BallTrackerConfig arg;
  for_each_config([&](const sk::BallTrackerConfig& cfg) {
    const double e = evaluate(d, cfg).kf;
    if (e < best) {
      best = e;
      arg = cfg;
    }
  });
  return arg;
}

// Maximum innovation likelihood over a grid: q in 10^[-2, 2] and sigma in 10^[-3.5, -1] by 1/8
// decade, c in {0 .. 20} (6,237 filter runs; ~0.1 s in Release).
sk::BallTrackerConfig fit(const std::vector<Row>& d) {
  sk::BallTrackerConfig best;
  double best_nll = std::numeric_limits<double>::infinity();
  for_each_config([&](const sk::BallTrackerConfig& cfg) {
    const double nll = evaluate(d, cfg).nll;
    if (nll < best_nll) {
      best_nll = nll;
      best = cfg;
    }
  });
  return best;
}

std::string path_of(const char* name) { return std::string(SEXTANT_SHARED_DATA_DIR) + "/course/w2/" + name + "/ball.csv"; }

}  // namespace

TEST(TrackerBallCsvHeldOut, NoiseFittedOnOneFileScoredOnTheOther) {
  for (const char* f : {"training5", "training6"})
    if (!std::filesystem::exists(path_of(f))) GTEST_SKIP() << "missing " << path_of(f);
  const auto d5 = load(path_of("training5")), d6 = load(path_of("training6"));
  ASSERT_EQ(d5.size(), 23u);
  ASSERT_EQ(d6.size(), 91u);
  struct Case {
    const char* train;
    const char* test;
    const std::vector<Row>* a;
    const std::vector<Row>* b;
  };
  for (const Case& c : {Case{"training5", "training6", &d5, &d6}, Case{"training6", "training5", &d6, &d5}}) {
    const sk::BallTrackerConfig cfg = fit(*c.a);
    const Scores in = evaluate(*c.a, cfg), out = evaluate(*c.b, cfg);
    const double lo = sk::chi_square_quantile(0.025, 2.0 * out.n) / out.n;
    const double hi = sk::chi_square_quantile(0.975, 2.0 * out.n) / out.n;
    std::printf("fit on %s: q=%.4g sigma=%.4g c=%.3g | in-sample RMSE kf=%.4f hold=%.4f NIS=%.3f | held-out %s n=%d "
                "RMSE kf=%.4f hold=%.4f finite-diff=%.4f; mean NIS=%.3f (95%% interval [%.3f, %.3f])\n",
                c.train, cfg.process_noise, cfg.measurement_sigma, cfg.measurement_sigma_range_coeff, in.kf, in.hold,
                in.nis, c.test, out.n, out.kf, out.hold, out.fd, out.nis, lo, hi);
    RecordProperty(std::string("heldout_") + c.test + "_rmse_kf", std::to_string(out.kf));
    RecordProperty(std::string("heldout_") + c.test + "_rmse_hold", std::to_string(out.hold));
    RecordProperty(std::string("heldout_") + c.test + "_nis", std::to_string(out.nis));
    EXPECT_TRUE(std::isfinite(out.nis) && std::isfinite(out.kf));
    // Second criterion: fit the one-step RMSE itself on the training file, score held out.
    const sk::BallTrackerConfig rc = fit_rmse(*c.a);
    const Scores rin = evaluate(*c.a, rc), rout = evaluate(*c.b, rc);
    const Scores oracle = evaluate(*c.b, fit_rmse(*c.b));  // tuned on the test file: a bound, not a result
    std::printf("RMSE fit on %s: q=%.4g sigma=%.4g c=%.3g | in-sample RMSE kf=%.4f | held-out %s RMSE kf=%.4f "
                "hold=%.4f; mean NIS=%.3f | best RMSE tuned on %s itself %.4f\n",
                c.train, rc.process_noise, rc.measurement_sigma, rc.measurement_sigma_range_coeff, rin.kf, c.test,
                rout.kf, rout.hold, rout.nis, c.test, oracle.kf);
    EXPECT_LE(rin.kf, in.kf + 1e-12);      // the RMSE fit is the grid's RMSE optimum
    EXPECT_LE(oracle.kf, rout.kf + 1e-12);  // and the test-file optimum bounds every held-out score
    EXPECT_LE(oracle.kf, out.kf + 1e-12);
    if (std::string(c.test) == "training5") {
      // Fitted on training6, held out on training5: the filter beats both baselines.
      EXPECT_LT(out.kf, out.hold);
      EXPECT_LT(out.kf, out.fd);
    }
    // Fitted on training5, held out on training6: the filter does NOT beat holding the last
    // measurement (0.047 vs 0.035 m) and its NIS is far outside the interval: training6 starts at
    // ~1.7 m range with 0.1-0.14 m measurement jumps (rows 1, 10, 23) that training5 (0.5-1.1 m,
    // no jump above 8 cm) cannot teach. Tuned on training6 itself for RMSE, the CV filter reaches
    // 0.0315 m only at the grid's corner (q = 100, sigma = 0.01, c = 20: NIS ~0.006, i.e. a
    // filter that no longer models its noise). Reported, not asserted.
  }
}
