#pragma once
// Single-target ball tracker: a 2D constant-velocity Kalman filter plus the track lifecycle.
//   none --detection--> tentative --confirm_hits accepted updates--> confirmed
//   tentative: a gated/missing frame drops it; confirmed: misses coast (predict only, the
//   covariance grows) until max_coast_s since the last accepted update or the position sigma
//   exceeds max_position_sigma, then the track is lost (back to none).
// Time comes from the caller's utime [us]; dt = utime - last utime, so the rate may vary. A
// non-increasing utime is skipped and counted, never thrown. Units of position follow the
// detections (pixels from the detector, metres from ball.csv); velocities per second.
// No heap allocation after construction.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>

#include "sextant/kalman/chi_square.hpp"
#include "sextant/kalman/constant_velocity.hpp"
#include "sextant/kalman/kalman_filter.hpp"

namespace sextant::kalman {

struct BallTrackerConfig {
  // Acceleration PSD [unit^2/s^3]. The three noise defaults are the maximum innovation-likelihood
  // fit on w2/training5 + training6 ball.csv (metres; tests/tracker_kalman reports the figures);
  // the pixel-space daemon overrides them.
  double process_noise = 0.63;
  // Measurement standard deviation at the origin [unit].
  double measurement_sigma = 0.0022;
  // Range growth of the measurement noise [1/unit^2]: sigma(z) = measurement_sigma * (1 + c |z|^2).
  // A ball position triangulated from a camera has an error growing ~ with range squared; 0 turns
  // it off (pixel detections).
  double measurement_sigma_range_coeff = 5.0;
  // Initial velocity standard deviation [unit/s] for a new track: a ball rolls at ~1-3 m/s.
  double initial_velocity_sigma = 3.0;
  // Probability of the chi2(2) NIS gate: 0.9997 rejects ~1 in 3000 true detections
  // (gate = -2 ln(1 - p) = 16.2).
  double gate_probability = 0.9997;
  // Accepted updates (including the first detection) before a track is confirmed.
  int confirm_hits = 3;
  // Longest coast since the last accepted update before the track is lost [s] (~10 frames at 30 Hz).
  double max_coast_s = 0.35;
  // Position standard deviation beyond which a coasting track is lost [unit].
  double max_position_sigma = 1.0;

  [[nodiscard]] std::string validate() const {
    if (!(process_noise > 0.0) || !std::isfinite(process_noise)) return "process_noise must be > 0";
    if (!(measurement_sigma > 0.0) || !std::isfinite(measurement_sigma))
      return "measurement_sigma must be > 0";
    if (!(measurement_sigma_range_coeff >= 0.0) || !std::isfinite(measurement_sigma_range_coeff))
      return "measurement_sigma_range_coeff must be >= 0";
    if (!(initial_velocity_sigma > 0.0) || !std::isfinite(initial_velocity_sigma))
      return "initial_velocity_sigma must be > 0";
    if (!(gate_probability > 0.0 && gate_probability < 1.0))
      return "gate_probability must be in (0, 1)";
    if (confirm_hits < 1) return "confirm_hits must be >= 1";
    if (!(max_coast_s > 0.0)) return "max_coast_s must be > 0";
    if (!(max_position_sigma > 0.0)) return "max_position_sigma must be > 0";
    return "";
  }
};

enum class TrackStatus { kNone, kTentative, kConfirmed };

struct TrackStepResult {
  TrackStatus status = TrackStatus::kNone;
  int used_detection = -1;   // index of the detection that updated the track, -1 if none
  double nis = std::numeric_limits<double>::quiet_NaN();  // NIS of that detection
  bool started = false;      // a new track began this step
  bool lost = false;         // the previous track was lost this step
};

class BallTracker {
 public:
  using Filter = KalmanFilter<4, 2>;

  // cfg must validate() == "" (checked by the caller; an invalid config is misuse).
  explicit BallTracker(const BallTrackerConfig& cfg)
      : cfg_(cfg), gate_(chi_square_quantile(cfg.gate_probability, 2.0)), h_(cv_observation()) {}

  // One frame at utime [us] with zero or more detections (positions). Picks the gated detection
  // of smallest NIS.
  TrackStepResult step(std::int64_t utime, std::span<const Eigen::Vector2d> detections) noexcept {
    TrackStepResult res;
    if (have_time_ && utime <= last_utime_) {
      ++skipped_;
      res.status = status_;
      return res;
    }
    if (status_ != TrackStatus::kNone) {
      const double dt = 1e-6 * static_cast<double>(utime - last_utime_);
      // Structured paths of KalmanFilter: same equations as predict(F, Q) / update(z, H, R) for
      // F = cv_transition(dt), H = cv_observation() (tests/tracker_kalman checks the equality).
      filter_.predict_constant_velocity(dt, cv_process_noise(dt, cfg_.process_noise));
      int best = -1;
      double best_nis = gate_;
      for (std::size_t i = 0; i < detections.size(); ++i) {
        const auto inn = filter_.innovate(detections[i], h_, measurement_covariance(detections[i]));
        if (inn.status != UpdateStatus::kInvalid && inn.nis <= best_nis) {
          best_nis = inn.nis;
          best = static_cast<int>(i);
        }
      }
      if (best >= 0 && filter_.update_leading(detections[best], measurement_covariance(detections[best]), gate_).accepted()) {
        res.used_detection = best;
        res.nis = best_nis;
        last_update_utime_ = utime;
        if (++hits_ >= cfg_.confirm_hits) status_ = TrackStatus::kConfirmed;
      } else {
        const double coast = 1e-6 * static_cast<double>(utime - last_update_utime_);
        const auto& p = filter_.covariance();
        const double sigma = std::sqrt(std::max(p(0, 0), p(1, 1)));
        if (status_ == TrackStatus::kTentative || coast > cfg_.max_coast_s ||
            sigma > cfg_.max_position_sigma) {
          status_ = TrackStatus::kNone;
          res.lost = true;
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

  // State extrapolated to utime + lookahead_s without changing the track (for publishing).
  void predict_ahead(double lookahead_s, CvState& x, CvMatrix& p) const noexcept {
    const CvMatrix f = cv_transition(lookahead_s);
    x = f * filter_.state();
    p = f * filter_.covariance() * f.transpose() + cv_process_noise(lookahead_s, cfg_.process_noise);
  }

  // R(z) = sigma(z)^2 I with sigma(z) = measurement_sigma * (1 + c |z|^2).
  [[nodiscard]] Eigen::Matrix2d measurement_covariance(const Eigen::Vector2d& z) const noexcept {
    const double sigma = cfg_.measurement_sigma * (1.0 + cfg_.measurement_sigma_range_coeff * z.squaredNorm());
    return Eigen::Matrix2d::Identity() * sigma * sigma;
  }

  [[nodiscard]] TrackStatus status() const noexcept { return status_; }
  [[nodiscard]] const Filter& filter() const noexcept { return filter_; }
  [[nodiscard]] double gate() const noexcept { return gate_; }
  [[nodiscard]] std::int64_t skipped_steps() const noexcept { return skipped_; }
  [[nodiscard]] const BallTrackerConfig& config() const noexcept { return cfg_; }

 private:
  void start(const Eigen::Vector2d& z) noexcept {
    CvState x;
    x << z, 0.0, 0.0;
    CvMatrix p = CvMatrix::Zero();
    const Eigen::Matrix2d r = measurement_covariance(z);
    p(0, 0) = p(1, 1) = r(0, 0);
    p(2, 2) = p(3, 3) = cfg_.initial_velocity_sigma * cfg_.initial_velocity_sigma;
    filter_.reset(x, p);
    hits_ = 1;
    status_ = hits_ >= cfg_.confirm_hits ? TrackStatus::kConfirmed : TrackStatus::kTentative;
  }

  BallTrackerConfig cfg_;
  double gate_;
  CvObs h_;
  Filter filter_;
  TrackStatus status_ = TrackStatus::kNone;
  int hits_ = 0;
  bool have_time_ = false;
  std::int64_t last_utime_ = 0;
  std::int64_t last_update_utime_ = 0;
  std::int64_t skipped_ = 0;
};

}  // namespace sextant::kalman
