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
#include "ball_csv_scoring.hpp"

namespace sk = sextant::kalman;

namespace {

using ball_csv::Row;
using ball_csv::Scores;
using ball_csv::evaluate;
using ball_csv::load;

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
