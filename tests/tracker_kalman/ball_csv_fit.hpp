#pragma once
// Maximum innovation-likelihood fit of the BallTracker IMM on w2 ball.csv files, shared by
// test_ball_csv.cpp and test_ball_csv_heldout.cpp: the ten noise / rate / initial-velocity
// parameters in log space (so all stay positive), minimised by Nelder-Mead (Nelder & Mead 1965;
// reflection 1, expansion 2, contraction 1/2, shrink 1/2), restarted from its best point.
// Deterministic (no random start).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "ball_csv_scoring.hpp"
#include "w2_ball_csv_config.hpp"

namespace ball_csv {

constexpr int kParams = 10;
using LogParams = std::array<double, kParams>;

inline const char* param_name(int i) {
  static const char* names[kParams] = {"process_noise",
                                       "manoeuvre_process_noise",
                                       "manoeuvre_position_psd",
                                       "measurement_sigma",
                                       "measurement_sigma_range_coeff",
                                       "lateral_sigma_ratio",
                                       "lateral_range_coeff_ratio",
                                       "manoeuvre_onset_rate",
                                       "manoeuvre_end_rate",
                                       "initial_velocity_sigma"};
  return names[i];
}

inline double* param_field(sk::BallTrackerConfig& c, int i) {
  double* f[kParams] = {&c.process_noise,
                        &c.manoeuvre_process_noise,
                        &c.manoeuvre_position_psd,
                        &c.measurement_sigma,
                        &c.measurement_sigma_range_coeff,
                        &c.lateral_sigma_ratio,
                        &c.lateral_range_coeff_ratio,
                        &c.manoeuvre_onset_rate,
                        &c.manoeuvre_end_rate,
                        &c.initial_velocity_sigma};
  return f[i];
}

// The w2 configuration (stale repeats skipped) with the parameters exp(lp).
inline sk::BallTrackerConfig config_of(const LogParams& lp) {
  sk::BallTrackerConfig c = sk::w2_ball_csv_config();
  for (int i = 0; i < kParams; ++i) *param_field(c, i) = std::exp(lp[i]);
  return c;
}

inline LogParams log_params_of(sk::BallTrackerConfig c) {
  LogParams lp{};
  for (int i = 0; i < kParams; ++i) lp[i] = std::log(*param_field(c, i));
  return lp;
}

// Start of every fit: round values of the right magnitude, not the w2 fit itself.
inline LogParams fit_start() {
  return {std::log(0.01), std::log(0.3), std::log(0.01), std::log(0.003), std::log(4.0), 0.0,
          std::log(0.1),  std::log(6.0), std::log(30.0), std::log(0.5)};
}

// Objective: sum over files of weight * total negative log predictive likelihood. Log parameters
// are kept in [-25, 12] (e^-25 ~ 1e-11: a PSD or coefficient that small is 0 for this data).
struct Objective {
  std::vector<const std::vector<Row>*> files;
  std::vector<double> weights;
  double operator()(const LogParams& lp) const {
    for (double v : lp)
      if (!(v >= -25.0 && v <= 12.0)) return std::numeric_limits<double>::infinity();
    const sk::BallTrackerConfig c = config_of(lp);
    double v = 0.0;
    for (std::size_t i = 0; i < files.size(); ++i) v += weights[i] * evaluate(*files[i], c).nll;
    return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
  }
};

inline LogParams nelder_mead(const Objective& f, LogParams x0, double step, int max_iter) {
  constexpr int n = kParams;
  std::array<LogParams, n + 1> pts;
  std::array<double, n + 1> val;
  pts.fill(x0);
  for (int i = 0; i < n; ++i) pts[i + 1][i] += step;
  for (int i = 0; i <= n; ++i) val[i] = f(pts[i]);
  for (int it = 0; it < max_iter; ++it) {
    std::array<int, n + 1> order;
    for (int i = 0; i <= n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](int a, int b) { return val[a] < val[b]; });
    const auto p0 = pts;
    const auto v0 = val;
    for (int i = 0; i <= n; ++i) {
      pts[i] = p0[order[i]];
      val[i] = v0[order[i]];
    }
    if (std::abs(val[n] - val[0]) < 1e-9) break;
    LogParams c{};
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) c[j] += pts[i][j] / n;
    auto along = [&](double a) {
      LogParams r;
      for (int j = 0; j < n; ++j) r[j] = c[j] + a * (pts[n][j] - c[j]);
      return r;
    };
    const LogParams xr = along(-1.0);
    const double fr = f(xr);
    if (fr < val[0]) {
      const LogParams xe = along(-2.0);
      const double fe = f(xe);
      pts[n] = fe < fr ? xe : xr;
      val[n] = std::min(fe, fr);
    } else if (fr < val[n - 1]) {
      pts[n] = xr;
      val[n] = fr;
    } else {
      const LogParams xc = along(0.5);
      const double fc = f(xc);
      if (fc < val[n]) {
        pts[n] = xc;
        val[n] = fc;
      } else {
        for (int i = 1; i <= n; ++i) {
          for (int j = 0; j < n; ++j) pts[i][j] = pts[0][j] + 0.5 * (pts[i][j] - pts[0][j]);
          val[i] = f(pts[i]);
        }
      }
    }
  }
  int best = 0;
  for (int i = 1; i <= n; ++i)
    if (val[i] < val[best]) best = i;
  return pts[best];
}

// Nelder-Mead from fit_start(), then restarts from the best point with smaller simplices.
inline sk::BallTrackerConfig fit(const Objective& f, int restarts = 2, int max_iter = 400) {
  LogParams x = fit_start();
  for (int r = 0; r < restarts; ++r) x = nelder_mead(f, x, r == 0 ? 1.0 : 0.3, max_iter);
  return config_of(x);
}

}  // namespace ball_csv
