// BallTracker's two-mode IMM, anisotropic measurement noise and stale-detection skipping:
//   - an IMM of two identical modes equals the single filter (the mixing of equal Gaussians is
//     the identity) on a seeded sequence with misses, clutter and a gap;
//   - on data simulated from the IMM's own generative model (Markov-switching constant-velocity
//     motion, a position random walk in the manoeuvre mode) the moment-matched one-step mean NIS
//     is ~2 (within 10%: the IMM is an approximation), and the IMM predicts better than either of
//     its modes alone;
//   - a bit-repeated detection is skipped as stale (state = the prediction), counted;
//   - validation names the new fields; steps and predictions allocate nothing.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "pixel_tracker_config.hpp"
#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/kalman/ball_tracker.hpp"
#include "sextant/kalman/chi_square.hpp"
#include "w2_ball_csv_config.hpp"

namespace sk = sextant::kalman;

namespace {

TEST(TrackerBallTrackerImm, IdenticalModesEqualTheSingleFilter) {
  const sk::BallTrackerConfig single = tracker_test::pixel_tracker_config();
  sk::BallTrackerConfig imm = single;
  imm.manoeuvre_process_noise = single.process_noise;  // two copies of the same model
  imm.lateral_sigma_ratio = 1.0;
  ASSERT_TRUE(imm.imm());
  ASSERT_FALSE(single.imm());
  sk::BallTracker a(single), b(imm);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd;
  std::int64_t t = 0;
  Eigen::Vector2d pos(20, 30), vel(40, -10);
  double worst = 0.0;
  for (int k = 0; k < 400; ++k) {
    t += (k == 200) ? 133'333 : 33'333;  // a 4-frame gap
    pos += vel * 1e-6 * 33'333;
    std::array<Eigen::Vector2d, 2> det{pos + Eigen::Vector2d(nd(rng), nd(rng)),
                                       Eigen::Vector2d(300 * nd(rng), 300 * nd(rng))};
    const std::size_t n = (k % 9 == 4) ? 0 : 2;
    const auto ra = a.step(t, std::span<const Eigen::Vector2d>(det.data(), n));
    const auto rb = b.step(t, std::span<const Eigen::Vector2d>(det.data(), n));
    ASSERT_EQ(ra.used_detection, rb.used_detection) << k;
    ASSERT_EQ(ra.status, rb.status) << k;
    const sk::MeasurementPrediction pa = a.predict_measurement(t + 33'333),
                                    pb = b.predict_measurement(t + 33'333);
    worst =
        std::max({worst, (a.filter().state() - b.filter().state()).cwiseAbs().maxCoeff() / 100.0,
                  (a.filter().covariance() - b.filter().covariance()).cwiseAbs().maxCoeff() /
                      a.filter().covariance().cwiseAbs().maxCoeff(),
                  (pa.mean - pb.mean).cwiseAbs().maxCoeff() / 100.0,
                  std::abs(pa.log_likelihood(pos) - pb.log_likelihood(pos))});
  }
  EXPECT_LT(worst, 1e-9);
}

// Simulates the IMM generative model at 30 Hz and scores one-step predictions.
struct SimScore {
  double nis = 0, rmse = 0;
  int n = 0;
};

SimScore simulate_and_score(const sk::BallTrackerConfig& truth, const sk::BallTrackerConfig& filter,
                            std::uint64_t seed, int steps) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> ud;
  const double dt = 1.0 / 30.0;
  Eigen::Vector4d x(0, 0, 1, 0.5);
  int mode = 0;
  sk::BallTracker tr(filter);
  const double sx = truth.measurement_sigma,
               sy = truth.measurement_sigma * truth.lateral_sigma_ratio;
  SimScore s;
  for (int k = 0; k < steps; ++k) {
    // Mode switch, then the exact discretisation of the mode's continuous model over dt.
    const double rate = mode == 0 ? truth.manoeuvre_onset_rate : truth.manoeuvre_end_rate;
    if (ud(rng) < -std::expm1(-rate * dt)) mode = 1 - mode;
    const double q = mode == 0 ? truth.process_noise : truth.manoeuvre_process_noise;
    for (int ax = 0; ax < 2; ++ax) {
      // [p, v] noise with covariance q [dt^3/3 dt^2/2; dt^2/2 dt] (Cholesky by hand).
      const double a = q * dt * dt * dt / 3, b = q * dt * dt / 2, c = q * dt;
      const double l11 = std::sqrt(a), l21 = b / l11, l22 = std::sqrt(c - l21 * l21);
      const double e1 = nd(rng), e2 = nd(rng);
      x(ax) += dt * x(2 + ax) + l11 * e1 +
               (mode == 1 ? std::sqrt(truth.manoeuvre_position_psd * dt) * nd(rng) : 0.0);
      x(2 + ax) += l21 * e1 + l22 * e2;
    }
    const Eigen::Vector2d z(x(0) + sx * nd(rng), x(1) + sy * nd(rng));
    const std::int64_t utime = std::llround((k + 1) * dt * 1e6);
    if (k >= 20) {
      const sk::MeasurementPrediction pm = tr.predict_measurement(utime);
      s.nis += pm.nis(z);
      s.rmse += (z - pm.mean).squaredNorm();
      ++s.n;
    }
    const std::array<Eigen::Vector2d, 1> det{z};
    (void)tr.step(utime, det);
  }
  s.nis /= s.n;
  s.rmse = std::sqrt(s.rmse / s.n);
  return s;
}

sk::BallTrackerConfig pixel_imm() {
  sk::BallTrackerConfig c = tracker_test::pixel_tracker_config();
  c.process_noise = 50.0;              // px^2/s^3: a smooth roll
  c.manoeuvre_process_noise = 5000.0;  // px^2/s^3: kicks and bounces
  c.manoeuvre_position_psd = 5.0;      // px^2/s
  c.manoeuvre_onset_rate = 1.0;        // 1/s
  c.manoeuvre_end_rate = 8.0;          // 1/s
  c.measurement_sigma = 1.0;           // px
  c.lateral_sigma_ratio = 0.5;         // anisotropic R
  c.gate_probability = 1.0 - 1e-12;    // consistency check: keep (almost) every update
  c.max_position_sigma = 1e6;
  return c;
}

TEST(TrackerBallTrackerImm, NisIsConsistentOnItsOwnModelAndBeatsEachMode) {
  const sk::BallTrackerConfig truth = pixel_imm();
  const int steps = 3000;
  const SimScore imm = simulate_and_score(truth, truth, 11, steps);
  sk::BallTrackerConfig quiet = truth, loud = truth;
  quiet.manoeuvre_process_noise = quiet.manoeuvre_position_psd = 0.0;  // single quiet filter
  loud.process_noise = truth.manoeuvre_process_noise;                  // single manoeuvre filter
  loud.manoeuvre_process_noise = loud.manoeuvre_position_psd = 0.0;
  const SimScore sq = simulate_and_score(truth, quiet, 11, steps),
                 sl = simulate_and_score(truth, loud, 11, steps);
  const double lo = sk::chi_square_quantile(0.025, 2.0 * imm.n) / imm.n,
               hi = sk::chi_square_quantile(0.975, 2.0 * imm.n) / imm.n;
  std::printf(
      "simulated IMM data, %d one-step predictions: IMM RMSE %.3f px, mean NIS %.3f ([%.3f, "
      "%.3f]); quiet-only "
      "RMSE %.3f (NIS %.2f), manoeuvre-only RMSE %.3f (NIS %.2f)\n",
      imm.n, imm.rmse, imm.nis, lo, hi, sq.rmse, sq.nis, sl.rmse, sl.nis);
  // The IMM's moment-matched predictive is an approximation of the true mixture posterior: over
  // seeds 11-14 its mean NIS is 1.83-2.03 (chi2 interval for n = 2980: [1.93, 2.07]), so the check
  // allows 10%; the single filters are far outside it (quiet-only 4.5-10.5, manoeuvre-only
  // 1.47-1.60).
  EXPECT_GT(imm.nis, 1.8);
  EXPECT_LT(imm.nis, 2.2);
  EXPECT_GT(sq.nis, 2.2);
  EXPECT_LT(sl.nis, 1.8);
  EXPECT_LT(imm.rmse, sq.rmse);
  EXPECT_LT(imm.rmse, sl.rmse);
}

TEST(TrackerBallTrackerImm, RepeatedDetectionIsSkippedAsStale) {
  sk::BallTrackerConfig c = tracker_test::pixel_tracker_config();
  c.skip_repeated_detections = true;
  sk::BallTracker tr(c);
  std::int64_t t = 0;
  for (int k = 0; k < 5; ++k) {
    std::array<Eigen::Vector2d, 1> det{Eigen::Vector2d(10.0 + k, 5.0)};
    EXPECT_FALSE(tr.step(t += 33'333, det).stale);
  }
  sk::CvState xp;
  sk::CvMatrix pp;
  tr.predict_ahead(0.033333, xp, pp);
  std::array<Eigen::Vector2d, 1> same{Eigen::Vector2d(14.0, 5.0)};  // bit-equal to the last one
  const auto r = tr.step(t += 33'333, same);
  EXPECT_TRUE(r.stale);
  EXPECT_EQ(r.used_detection, -1);
  EXPECT_EQ(r.status, sk::TrackStatus::kCoasting);
  EXPECT_EQ(tr.stale_detections(), 1);
  EXPECT_LT((tr.filter().state() - xp).cwiseAbs().maxCoeff(), 1e-9);  // predicted, not updated
  // Off: the same repeat is an ordinary measurement.
  c.skip_repeated_detections = false;
  sk::BallTracker plain(c);
  t = 0;
  for (int k = 0; k < 5; ++k) {
    std::array<Eigen::Vector2d, 1> det{Eigen::Vector2d(10.0 + k, 5.0)};
    (void)plain.step(t += 33'333, det);
  }
  EXPECT_EQ(plain.step(t += 33'333, same).used_detection, 0);
  EXPECT_EQ(plain.stale_detections(), 0);
}

TEST(TrackerBallTrackerImm, AnisotropicRangeDependentMeasurementNoise) {
  const sk::BallTrackerConfig c = sk::w2_ball_csv_config();
  const sk::BallTracker tr(c);
  const Eigen::Vector2d p(1.5, 0.2);
  const double rho2 = p.squaredNorm();
  const Eigen::Matrix2d r = tr.measurement_covariance(p);
  const double sx = c.measurement_sigma * (1 + c.measurement_sigma_range_coeff * rho2);
  const double sy = c.measurement_sigma * c.lateral_sigma_ratio *
                    (1 + c.measurement_sigma_range_coeff * c.lateral_range_coeff_ratio * rho2);
  EXPECT_DOUBLE_EQ(r(0, 0), sx * sx);
  EXPECT_DOUBLE_EQ(r(1, 1), sy * sy);
  EXPECT_EQ(r(0, 1), 0.0);
  EXPECT_GT(r(0, 0), 10.0 * r(1, 1));  // depth noise dominates at 1.5 m
}

TEST(TrackerBallTrackerImm, ValidationNamesTheNewFields) {
  EXPECT_EQ(sk::w2_ball_csv_config().validate(), "");
  sk::BallTrackerConfig c = sk::w2_ball_csv_config();
  c.manoeuvre_process_noise = -1;
  EXPECT_NE(c.validate().find("manoeuvre_process_noise"), std::string::npos);
  c = sk::w2_ball_csv_config();
  c.manoeuvre_position_psd = std::nan("");
  EXPECT_NE(c.validate().find("manoeuvre_position_psd"), std::string::npos);
  c = sk::w2_ball_csv_config();
  c.manoeuvre_onset_rate = 0;
  EXPECT_NE(c.validate().find("manoeuvre_onset_rate"), std::string::npos);
  c = sk::w2_ball_csv_config();
  c.manoeuvre_end_rate = -3;
  EXPECT_NE(c.validate().find("manoeuvre_end_rate"), std::string::npos);
  c = sk::w2_ball_csv_config();
  c.lateral_sigma_ratio = 0;
  EXPECT_NE(c.validate().find("lateral_sigma_ratio"), std::string::npos);
  c = sk::w2_ball_csv_config();
  c.lateral_range_coeff_ratio = -1;
  EXPECT_NE(c.validate().find("lateral_range_coeff_ratio"), std::string::npos);
  // Rates are irrelevant (and unchecked) without the IMM.
  c = {};
  c.manoeuvre_onset_rate = 0;
  EXPECT_EQ(c.validate(), "");
}

TEST(TrackerBallTrackerImm, ImmStepAndPredictionAllocateNothing) {
  for (bool per_mode : {false, true}) {
    sk::BallTrackerConfig c = sk::w2_ball_csv_config();
    c.gate_per_mode = per_mode;
    sk::BallTracker tr(c);
    tr.set_region({-5.0, -5.0}, {5.0, 5.0});
    std::mt19937_64 rng(3);
    std::normal_distribution<double> nd;
    std::array<Eigen::Vector2d, 3> det;
    double sink = 0.0;
    sextant::AllocationScope scope;
    for (int k = 0; k < 2000; ++k) {
      det[0] = Eigen::Vector2d(1.5 - 0.0005 * k + 0.01 * nd(rng), 0.2 + 0.005 * nd(rng));
      det[1] = Eigen::Vector2d(nd(rng), nd(rng));
      det[2] = (k % 5 == 0) ? det[0] : det[0] + Eigen::Vector2d(0.05, 0.0);
      const std::size_t n = (k % 7 == 0 || k % 101 < 12) ? 0 : 3;  // single misses and long coasts
      const std::int64_t t = k * 33'333;
      const auto r = tr.step(t, std::span<const Eigen::Vector2d>(det.data(), n));
      sink += r.lost ? tr.lost_filter().state()(0) : 0.0;
      const sk::MeasurementPrediction pm = tr.predict_measurement(t + 33'333);
      if (pm.modes > 0)
        sink += pm.nis(det[0]) + pm.log_likelihood(det[0]) + tr.manoeuvre_probability();
      sk::CvState x;
      sk::CvMatrix p;
      tr.predict_ahead(0.1, x, p);
    }
    EXPECT_EQ(scope.count(), 0u) << per_mode;
    EXPECT_TRUE(std::isfinite(sink));
  }
}

}  // namespace
