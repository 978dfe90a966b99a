#pragma once
// Single-target ball tracker: a 2D constant-velocity Kalman filter (or a two-mode IMM of them)
// plus the track lifecycle:
//   none --detection--> tentative --confirm_hits accepted updates--> confirmed
//   confirmed --frame without a gated detection--> coasting (predict only, the covariance grows)
//   coasting --gated detection--> confirmed (re-acquired: the same track, hits continue)
//   tentative --frame without a gated detection--> lost (LossReason::kUnconfirmed)
//   a frame without a gated detection ends a confirmed/coasting track (lost instead of
//     coasting) when, after the prediction, the time since the last accepted update
//     exceeds max_coast_s (kCoastTime), the position sigma exceeds max_position_sigma
//     (kCovariance) or the position leaves the region set by set_region() (kLeftRegion).
// A lost track is reported once (TrackStepResult::lost and loss_reason); a detection in the same
// step starts the next track (started), so a caller sees both the end and the new start.
//
// Gate. The NIS of a detection z against the moment-matched prior N(H x, S) of the modes,
// S = H P H^T + R, must be within the chi2(2) quantile of gate_probability. With gate_per_mode
// (IMM), z is gated in when its NIS against some mode's predicted measurement,
// (z - H x_j)^T S_j^-1 (z - H x_j) with S_j = H P_j H^T + R, is within it: the manoeuvre mode's
// S_j is the largest, so a manoeuvre keeps its detections even while the mode is improbable.
// Either way S grows with every missed update (P is predicted over the whole time since the last
// update), so the gate widens while a track coasts. Among gated detections the one of largest
// predictive density (the mode mixture; smallest NIS for the single filter) updates the track.
//
// Time comes from the caller's utime [us]; dt = utime - last utime, so the rate may vary (frame
// gaps are predicted over their true length). A non-increasing utime is skipped and counted,
// never thrown. Units of position follow the detections (pixels from the detector, metres from
// ball.csv); velocities per second. No heap allocation after construction.
//
// Motion model. By default a single constant-velocity filter with acceleration PSD
// q = process_noise. With manoeuvre noise configured, an interacting multiple model (IMM; Blom &
// Bar-Shalom 1988; Bar-Shalom, Li & Kirubarajan 2001, section 11.6.6) of two constant-velocity
// filters sharing F, H and R: a quiet mode (process_noise) and a manoeuvre mode
// (manoeuvre_process_noise plus a position random walk: a kick, a bounce, a jump of the detected
// position), switching as a continuous-time Markov chain, so over dt
//   P(quiet -> manoeuvre) = 1 - exp(-manoeuvre_onset_rate dt),
//   P(manoeuvre -> quiet) = 1 - exp(-manoeuvre_end_rate dt).
// Per step (11.6.6-1 .. -21): mixing c_j = sum_i pi_ij mu_i, mu_{i|j} = pi_ij mu_i / c_j, mixed
// x_0j, P_0j; mode-matched predict and Joseph update; mode likelihoods L_j = N(z; H x_j, S_j);
// mu_j = L_j c_j / sum; output x = sum mu_j x_j, P = sum mu_j (P_j + (x_j - x)(x_j - x)^T).
// The reported NIS uses the moment-matched prior of the modes (the same Gaussian the filter
// reports as its prediction); the gate is described above.
//
// Measurement noise R = diag(sigma_x^2, sigma_y^2) at the predicted position p (the detection's
// own position only when a track starts):
//   sigma_x(p) = measurement_sigma (1 + c |p|^2),
//   sigma_y(p) = measurement_sigma * lateral_sigma_ratio * (1 + c * lateral_range_coeff_ratio
//   |p|^2),
// with c = measurement_sigma_range_coeff. In ball.csv x is the camera's depth axis: a position
// triangulated from a ground-plane camera has a depth error growing ~ with range squared and a
// much smaller lateral error. Evaluating R at the prediction (not the detection) makes the
// innovation density a proper density of z (the likelihood fit needs that).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>

#include "sextant/kalman/chi_square.hpp"
#include "sextant/kalman/constant_velocity.hpp"
#include "sextant/kalman/kalman_filter.hpp"

namespace sextant::kalman {

struct BallTrackerConfig {
  // Single-filter defaults (q, sigma, c): the previous maximum innovation-likelihood grid fit on
  // w2/training5 + training6 ball.csv (metres). The IMM configuration that meets the w2 one-step
  // prediction criteria is w2_ball_csv_config() (w2_ball_csv_config.hpp). Pixel-space users
  // (daemons/tracker, tools/track_render) override the dimensional fields.
  // Acceleration PSD of the (quiet-mode) constant-velocity filter [unit^2/s^3].
  double process_noise = 0.63;
  // Measurement standard deviation of x at the origin [unit].
  double measurement_sigma = 0.0022;
  // Range growth of the measurement noise [1/unit^2]: sigma_x = measurement_sigma (1 + c |p|^2).
  // A ball position triangulated from a camera has an error growing ~ with range squared; 0 turns
  // it off (pixel detections).
  double measurement_sigma_range_coeff = 5.0;
  // sigma_y / sigma_x at the origin [-]: 1 = isotropic (default).
  double lateral_sigma_ratio = 1.0;
  // Range growth of sigma_y as a fraction of that of sigma_x [-]: 1 = isotropic (default).
  double lateral_range_coeff_ratio = 1.0;
  // Acceleration PSD of the manoeuvre mode [unit^2/s^3]. This or manoeuvre_position_psd > 0 turns
  // the two-mode IMM on; both 0 (default) = the single filter.
  double manoeuvre_process_noise = 0.0;
  // Position white-noise PSD of the manoeuvre mode [unit^2/s]: Q_manoeuvre += diag(psd dt, psd dt,
  // 0, 0), a step of the detected position (w2/training6 0-based rows 10, 23, 36: 0.06-0.14 m
  // steps that persist) that acceleration noise alone models poorly. 0 = off.
  double manoeuvre_position_psd = 0.0;
  // Rates of quiet -> manoeuvre and manoeuvre -> quiet switches [1/s] (IMM only; the defaults are
  // w2_ball_csv_config()'s fit rounded).
  double manoeuvre_onset_rate = 6.0;
  double manoeuvre_end_rate = 34.0;
  // Initial velocity standard deviation [unit/s] for a new track: a ball rolls at ~1-3 m/s.
  double initial_velocity_sigma = 3.0;
  // An exactly repeated detection (first detection bit-equal to the last one seen) is a stale
  // detector output, not a measurement: the frame is treated as having no detection. Off by
  // default: a pixel centroid of a still ball can legitimately repeat; ball.csv's repeats (three
  // training6 rows bit-identical to 9 digits right after a 4-frame gap) are stale.
  bool skip_repeated_detections = false;
  // Gate on each mode's predicted measurement instead of their moment-matched prior (IMM only;
  // header comment). Off by default: w2_ball_csv_config() was fitted with the combined gate.
  bool gate_per_mode = false;
  // Probability of the chi2(2) NIS gate: 0.9997 rejects ~1 in 3000 true detections
  // (gate = -2 ln(1 - p) = 16.2).
  double gate_probability = 0.9997;
  // Accepted updates (including the first detection) before a track is confirmed.
  int confirm_hits = 3;
  // Longest coast since the last accepted update before the track is lost [s] (~10 frames at 30
  // Hz).
  double max_coast_s = 0.35;
  // Position standard deviation beyond which a coasting track is lost [unit].
  double max_position_sigma = 1.0;

  [[nodiscard]] bool imm() const noexcept {
    return manoeuvre_process_noise > 0.0 || manoeuvre_position_psd > 0.0;
  }

  [[nodiscard]] std::string validate() const {
    auto pos = [](double v) { return v > 0.0 && std::isfinite(v); };
    auto nonneg = [](double v) { return v >= 0.0 && std::isfinite(v); };
    if (!pos(process_noise)) return "process_noise must be > 0";
    if (!pos(measurement_sigma)) return "measurement_sigma must be > 0";
    if (!nonneg(measurement_sigma_range_coeff)) return "measurement_sigma_range_coeff must be >= 0";
    if (!pos(lateral_sigma_ratio)) return "lateral_sigma_ratio must be > 0";
    if (!nonneg(lateral_range_coeff_ratio)) return "lateral_range_coeff_ratio must be >= 0";
    if (!nonneg(manoeuvre_process_noise)) return "manoeuvre_process_noise must be >= 0";
    if (!nonneg(manoeuvre_position_psd)) return "manoeuvre_position_psd must be >= 0";
    if (imm() && !pos(manoeuvre_onset_rate)) return "manoeuvre_onset_rate must be > 0";
    if (imm() && !pos(manoeuvre_end_rate)) return "manoeuvre_end_rate must be > 0";
    if (!pos(initial_velocity_sigma)) return "initial_velocity_sigma must be > 0";
    if (!(gate_probability > 0.0 && gate_probability < 1.0))
      return "gate_probability must be in (0, 1)";
    if (confirm_hits < 1) return "confirm_hits must be >= 1";
    if (!(max_coast_s > 0.0)) return "max_coast_s must be > 0";
    if (!(max_position_sigma > 0.0)) return "max_position_sigma must be > 0";
    return "";
  }
};

enum class TrackStatus { kNone, kTentative, kConfirmed, kCoasting };

// Why a track ended (header comment).
enum class LossReason { kNone, kUnconfirmed, kCoastTime, kCovariance, kLeftRegion };

[[nodiscard]] constexpr const char* loss_reason_name(LossReason r) noexcept {
  switch (r) {
    case LossReason::kUnconfirmed:
      return "unconfirmed";
    case LossReason::kCoastTime:
      return "coast_time";
    case LossReason::kCovariance:
      return "covariance";
    case LossReason::kLeftRegion:
      return "left_region";
    default:
      return "none";
  }
}

struct TrackStepResult {
  TrackStatus status = TrackStatus::kNone;
  int used_detection = -1;  // index of the detection that updated the track, -1 if none
  double nis = std::numeric_limits<double>::quiet_NaN();  // NIS of that detection
  bool started = false;                                   // a new track began this step
  bool lost = false;                                      // the previous track was lost this step
  LossReason loss_reason = LossReason::kNone;             // why (when lost)
  bool reacquired = false;  // a coasting track was updated again this step
  bool stale = false;       // the detections repeated the previous frame's: treated as none
};

// The filter's one-step predictive distribution of the next measurement: the per-mode Gaussians
// N(mode_mean[j], mode_cov[j]) with weights weight[j] (j < modes), and their moment-matched
// Gaussian N(mean, cov). Covariances include R.
struct MeasurementPrediction {
  int modes = 0;  // 0: no track
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
  std::array<double, 2> weight{};
  std::array<Eigen::Vector2d, 2> mode_mean{};
  std::array<Eigen::Matrix2d, 2> mode_cov{};

  // (z - mean)^T cov^-1 (z - mean).
  [[nodiscard]] double nis(const Eigen::Vector2d& z) const noexcept {
    const Eigen::Vector2d e = z - mean;
    return e.dot(inverse2(cov) * e);
  }
  // log of the mixture density sum_j weight_j N(z; mode_mean_j, mode_cov_j) (log-sum-exp); -inf
  // when modes == 0.
  [[nodiscard]] double log_likelihood(const Eigen::Vector2d& z) const noexcept {
    std::array<double, 2> l{};
    double m = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < modes; ++j) {
      l[j] = std::log(weight[j]) + gaussian_log_pdf(z - mode_mean[j], mode_cov[j]);
      m = std::max(m, l[j]);
    }
    double s = 0.0;
    for (int j = 0; j < modes; ++j) s += std::exp(l[j] - m);
    return m + std::log(s);
  }
  [[nodiscard]] static Eigen::Matrix2d inverse2(const Eigen::Matrix2d& s) noexcept {
    const double det = s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0);
    return (Eigen::Matrix2d() << s(1, 1), -s(0, 1), -s(1, 0), s(0, 0)).finished() / det;
  }
  // log N(e; 0, S) for a 2x2 S.
  [[nodiscard]] static double gaussian_log_pdf(const Eigen::Vector2d& e,
                                               const Eigen::Matrix2d& s) noexcept {
    const double det = s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0);
    return -0.5 * (std::log(det) + e.dot(inverse2(s) * e)) - std::log(2.0 * M_PI);
  }
};

class BallTracker {
 public:
  using Filter = KalmanFilter<4, 2>;

  // cfg must validate() == "" (checked by the caller; an invalid config is misuse).
  explicit BallTracker(const BallTrackerConfig& cfg)
      : cfg_(cfg),
        gate_(chi_square_quantile(cfg.gate_probability, 2.0)),
        h_(cv_observation()),
        modes_(cfg.imm() ? 2 : 1) {
    q_[0] = cfg.process_noise;
    q_[1] = cfg.manoeuvre_process_noise;
  }

  // After a clock step (the daemon runtime confirmed a time jump): no prediction can span it, so
  // the track ends without a loss report and the next frame may be older than the last one.
  void restart_time() noexcept {
    have_time_ = false;
    have_last_detection_ = false;
    status_ = TrackStatus::kNone;
  }

  // One frame at utime [us] with zero or more detections (positions). Picks the gated detection
  // of smallest NIS.
  TrackStepResult step(std::int64_t utime, std::span<const Eigen::Vector2d> detections) noexcept {
    TrackStepResult res;
    if (have_time_ && utime <= last_utime_) {
      ++skipped_;
      res.status = status_;
      return res;
    }
    if (cfg_.skip_repeated_detections && !detections.empty()) {
      const bool repeat = have_last_detection_ && detections[0] == last_detection_;
      if (detections[0].allFinite()) {
        last_detection_ = detections[0];
        have_last_detection_ = true;
      }
      if (repeat) {
        ++stale_;
        res.stale = true;
        detections = {};
      }
    }
    if (status_ != TrackStatus::kNone) {
      const double dt = 1e-6 * static_cast<double>(utime - last_utime_);
      std::array<double, 2> c{};
      predict_modes(dt, mode_, c);
      CvState xp;
      CvMatrix pp;
      combine(mode_, c, xp, pp);
      const Eigen::Matrix2d r = measurement_covariance(xp.head<2>());
      Filter prior;
      prior.reset(xp, pp);
      int best = -1;
      double best_ll = -std::numeric_limits<double>::infinity(), best_nis = 0.0;
      for (std::size_t i = 0; i < detections.size(); ++i) {
        if (!detections[i].allFinite()) continue;
        const auto inn = prior.innovate(detections[i], h_, r);
        const bool in = (cfg_.gate_per_mode && modes_ == 2)
                            ? gated(detections[i], r)
                            : inn.status != UpdateStatus::kInvalid && inn.nis <= gate_;
        if (!in) continue;
        const double ll = modes_ == 2 ? mixture_log_likelihood(detections[i], r, c) : -inn.nis;
        if (ll > best_ll) {
          best_ll = ll;
          best = static_cast<int>(i);
          best_nis = inn.nis;
        }
      }
      bool accepted = false;
      if (best >= 0) accepted = update_modes(detections[best], r, c);
      if (accepted) {
        res.used_detection = best;
        res.nis = best_nis;
        res.reacquired = status_ == TrackStatus::kCoasting;
        last_update_utime_ = utime;
        ++hits_;
        if (status_ == TrackStatus::kCoasting || hits_ >= cfg_.confirm_hits)
          status_ = TrackStatus::kConfirmed;
      } else {
        mu_ = c;  // no measurement: the mode probabilities are the predicted ones
      }
      combine(mode_, mu_, xp, pp);
      out_.reset(xp, pp);
      if (!accepted) {
        const double coast = 1e-6 * static_cast<double>(utime - last_update_utime_);
        const double sigma = std::sqrt(std::max(pp(0, 0), pp(1, 1)));
        LossReason why = LossReason::kNone;
        if (status_ == TrackStatus::kTentative) {
          why = LossReason::kUnconfirmed;
        } else if (have_region_ && !(xp(0) >= region_lo_(0) && xp(0) <= region_hi_(0) &&
                                     xp(1) >= region_lo_(1) && xp(1) <= region_hi_(1))) {
          why = LossReason::kLeftRegion;
        } else if (coast > cfg_.max_coast_s) {
          why = LossReason::kCoastTime;
        } else if (sigma > cfg_.max_position_sigma) {
          why = LossReason::kCovariance;
        }
        if (why != LossReason::kNone) {
          lost_ = out_;
          status_ = TrackStatus::kNone;
          res.lost = true;
          res.loss_reason = why;
        } else {
          status_ = TrackStatus::kCoasting;
        }
      }
    }
    if (status_ == TrackStatus::kNone && res.used_detection < 0) {
      for (std::size_t i = 0; i < detections.size(); ++i) {
        if (!detections[i].allFinite()) continue;
        start(detections[i]);
        res.used_detection = static_cast<int>(i);
        res.started = true;
        last_update_utime_ = utime;
        break;
      }
    }
    last_utime_ = utime;
    have_time_ = true;
    res.status = status_;
    return res;
  }

  // State extrapolated to utime + lookahead_s without changing the track (for publishing): the
  // moment-matched prior of the modes (the single filter's prior without IMM).
  void predict_ahead(double lookahead_s, CvState& x, CvMatrix& p) const noexcept {
    std::array<Filter, 2> m = mode_;
    std::array<double, 2> c{};
    predict_modes(lookahead_s, m, c);
    combine(m, c, x, p);
  }

  // One-step predictive distribution of a measurement at utime [us] (> the last step's utime),
  // without changing the track; modes == 0 when there is no track.
  [[nodiscard]] MeasurementPrediction predict_measurement(std::int64_t utime) const noexcept {
    MeasurementPrediction out;
    if (status_ == TrackStatus::kNone) return out;
    std::array<Filter, 2> m = mode_;
    std::array<double, 2> c{};
    predict_modes(1e-6 * static_cast<double>(utime - last_utime_), m, c);
    CvState x;
    CvMatrix p;
    combine(m, c, x, p);
    const Eigen::Matrix2d r = measurement_covariance(x.head<2>());
    out.modes = modes_;
    out.mean = x.head<2>();
    out.cov = p.topLeftCorner<2, 2>() + r;
    for (int j = 0; j < modes_; ++j) {
      out.weight[j] = c[j];
      out.mode_mean[j] = m[j].state().head<2>();
      out.mode_cov[j] = m[j].covariance().topLeftCorner<2, 2>() + r;
    }
    return out;
  }

  // R(p) = diag(sigma_x(p)^2, sigma_y(p)^2) (header comment) at position p [unit].
  [[nodiscard]] Eigen::Matrix2d measurement_covariance(const Eigen::Vector2d& p) const noexcept {
    const double rho2 = p.squaredNorm();
    const double c = cfg_.measurement_sigma_range_coeff;
    const double sx = cfg_.measurement_sigma * (1.0 + c * rho2);
    const double sy = cfg_.measurement_sigma * cfg_.lateral_sigma_ratio *
                      (1.0 + c * cfg_.lateral_range_coeff_ratio * rho2);
    return Eigen::Vector2d(sx * sx, sy * sy).asDiagonal();
  }

  // Positions outside [lo, hi] (per axis, inclusive) end a coasting track (kLeftRegion): the
  // image for pixel tracks. Kept until changed; clear_region() turns the check off (default).
  void set_region(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) noexcept {
    region_lo_ = lo;
    region_hi_ = hi;
    have_region_ = true;
  }
  void clear_region() noexcept { have_region_ = false; }

  [[nodiscard]] TrackStatus status() const noexcept { return status_; }
  // The combined (moment-matched, IMM) posterior; the single filter without IMM.
  [[nodiscard]] const Filter& filter() const noexcept { return out_; }
  // The last (coasted) state of the most recently lost track: valid after a step with lost, even
  // when the same step started the next track.
  [[nodiscard]] const Filter& lost_filter() const noexcept { return lost_; }
  // Posterior probability of the manoeuvre mode (0 without IMM).
  [[nodiscard]] double manoeuvre_probability() const noexcept { return modes_ == 2 ? mu_[1] : 0.0; }
  [[nodiscard]] double gate() const noexcept { return gate_; }
  [[nodiscard]] std::int64_t skipped_steps() const noexcept { return skipped_; }
  // Frames whose detections repeated the previous frame's (skip_repeated_detections).
  [[nodiscard]] std::int64_t stale_detections() const noexcept { return stale_; }
  [[nodiscard]] const BallTrackerConfig& config() const noexcept { return cfg_; }

 private:
  // Mixing and mode-matched prediction over dt: m holds the posterior modes (mu_) on entry and
  // the predicted modes on exit; c the predicted mode probabilities.
  void predict_modes(double dt, std::array<Filter, 2>& m, std::array<double, 2>& c) const noexcept {
    if (modes_ == 1) {
      c = {1.0, 0.0};
      m[0].predict_constant_velocity(dt, cv_process_noise(dt, q_[0]));
      return;
    }
    const double p01 = -std::expm1(-cfg_.manoeuvre_onset_rate * dt);  // quiet -> manoeuvre
    const double p10 = -std::expm1(-cfg_.manoeuvre_end_rate * dt);    // manoeuvre -> quiet
    const double pi[2][2] = {{1.0 - p01, p01}, {p10, 1.0 - p10}};
    std::array<Filter, 2> mixed;
    for (int j = 0; j < 2; ++j) {
      c[j] = pi[0][j] * mu_[0] + pi[1][j] * mu_[1];
      if (!(c[j] > 0.0)) {  // dt = 0 with mode j at probability 0: nothing flows into j
        mixed[j] = m[j];
        continue;
      }
      const std::array<double, 2> w{pi[0][j] * mu_[0] / c[j], pi[1][j] * mu_[1] / c[j]};
      CvState x;
      CvMatrix p;
      combine(m, w, x, p);
      mixed[j].reset(x, p);
    }
    for (int j = 0; j < 2; ++j) {
      CvMatrix q = cv_process_noise(dt, q_[j]);
      if (j == 1) {
        q(0, 0) += cfg_.manoeuvre_position_psd * dt;
        q(1, 1) += cfg_.manoeuvre_position_psd * dt;
      }
      mixed[j].predict_constant_velocity(dt, q);
      m[j] = mixed[j];
    }
  }

  // True if z is within the gate of some mode's predicted measurement (header comment); mode_
  // holds the predicted modes.
  [[nodiscard]] bool gated(const Eigen::Vector2d& z, const Eigen::Matrix2d& r) const noexcept {
    for (int j = 0; j < modes_; ++j) {
      const Eigen::Matrix2d s = mode_[j].covariance().topLeftCorner<2, 2>() + r;
      const double det = s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0);
      if (!(s(0, 0) > 0.0 && det > 0.0)) continue;
      const Eigen::Vector2d e = z - mode_[j].state().head<2>();
      if (e.dot(MeasurementPrediction::inverse2(s) * e) <= gate_) return true;
    }
    return false;
  }

  // log sum_j c_j N(z; H x_j, S_j) over the predicted modes.
  [[nodiscard]] double mixture_log_likelihood(const Eigen::Vector2d& z, const Eigen::Matrix2d& r,
                                              const std::array<double, 2>& c) const noexcept {
    MeasurementPrediction m;
    m.modes = modes_;
    for (int j = 0; j < modes_; ++j) {
      m.weight[j] = modes_ == 1 ? 1.0 : c[j];
      m.mode_mean[j] = mode_[j].state().head<2>();
      m.mode_cov[j] = mode_[j].covariance().topLeftCorner<2, 2>() + r;
    }
    return m.log_likelihood(z);
  }

  // Joseph update of every mode with z; mu_ from the mode likelihoods (log-sum-exp). False (modes
  // untouched) if an innovation covariance is not positive definite.
  bool update_modes(const Eigen::Vector2d& z, const Eigen::Matrix2d& r,
                    const std::array<double, 2>& c) noexcept {
    std::array<double, 2> logl{};
    for (int j = 0; j < modes_; ++j) {
      const Eigen::Matrix2d s = mode_[j].covariance().topLeftCorner<2, 2>() + r;
      if (!(s(0, 0) > 0.0 && s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0) > 0.0)) return false;
      logl[j] = std::log(c[j]) +
                MeasurementPrediction::gaussian_log_pdf(z - mode_[j].state().head<2>(), s);
    }
    std::array<Filter, 2> next = mode_;
    for (int j = 0; j < modes_; ++j)
      if (!next[j].update_leading(z, r).accepted()) return false;
    mode_ = next;
    if (modes_ == 1) {
      mu_ = {1.0, 0.0};
      return true;
    }
    const double mx = std::max(logl[0], logl[1]);
    const double e0 = std::exp(logl[0] - mx), e1 = std::exp(logl[1] - mx);
    mu_ = {e0 / (e0 + e1), e1 / (e0 + e1)};
    return true;
  }

  // x = sum w_j x_j, P = sum w_j (P_j + (x_j - x)(x_j - x)^T) over the modes.
  void combine(const std::array<Filter, 2>& m, const std::array<double, 2>& w, CvState& x,
               CvMatrix& p) const noexcept {
    if (modes_ == 1) {
      x = m[0].state();
      p = m[0].covariance();
      return;
    }
    x = w[0] * m[0].state() + w[1] * m[1].state();
    p = CvMatrix::Zero();
    for (int j = 0; j < 2; ++j) {
      const CvState d = m[j].state() - x;
      p.noalias() += w[j] * (m[j].covariance() + d * d.transpose());
    }
  }

  void start(const Eigen::Vector2d& z) noexcept {
    CvState x;
    x << z, 0.0, 0.0;
    CvMatrix p = CvMatrix::Zero();
    const Eigen::Matrix2d r = measurement_covariance(z);
    p(0, 0) = r(0, 0);
    p(1, 1) = r(1, 1);
    p(2, 2) = p(3, 3) = cfg_.initial_velocity_sigma * cfg_.initial_velocity_sigma;
    for (auto& f : mode_) f.reset(x, p);
    out_.reset(x, p);
    // A new track starts in the chain's stationary distribution.
    if (modes_ == 2) {
      const double on = cfg_.manoeuvre_onset_rate, off = cfg_.manoeuvre_end_rate;
      mu_ = {off / (on + off), on / (on + off)};
    } else {
      mu_ = {1.0, 0.0};
    }
    hits_ = 1;
    status_ = hits_ >= cfg_.confirm_hits ? TrackStatus::kConfirmed : TrackStatus::kTentative;
  }

  BallTrackerConfig cfg_;
  double gate_;
  CvObs h_;
  int modes_;
  std::array<double, 2> q_{};
  std::array<Filter, 2> mode_{};
  std::array<double, 2> mu_{1.0, 0.0};
  Filter out_;
  Filter lost_;
  TrackStatus status_ = TrackStatus::kNone;
  int hits_ = 0;
  bool have_time_ = false;
  bool have_region_ = false;
  Eigen::Vector2d region_lo_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d region_hi_ = Eigen::Vector2d::Zero();
  bool have_last_detection_ = false;
  Eigen::Vector2d last_detection_ = Eigen::Vector2d::Zero();
  std::int64_t last_utime_ = 0;
  std::int64_t last_update_utime_ = 0;
  std::int64_t skipped_ = 0;
  std::int64_t stale_ = 0;
};

}  // namespace sextant::kalman
