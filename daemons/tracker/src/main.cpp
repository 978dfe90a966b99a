// tracker: camera images -> ball detections -> constant-velocity Kalman track.
// Subscribes sextant::image_t on camera_in (RGB8/BGR8 raw, PNG, JPEG) and, optionally,
// sextant::ball_detections_t on detections_in (detectors running elsewhere); runs
// sextant::ball_detector (LUT colour model, morphology, blobs) and sextant::kalman::BallTracker
// (two-mode IMM, per-mode NIS gate, track lifecycle with coasting, re-acquisition and loss);
// publishes ball_detections_t on detections_out and track_state_t on track_out for every accepted
// frame (plus a LOST message, with its reason, for the frame a track ends in), and its status
// (detail: counters, track, NIS, losses by reason, drops). Defaults: tracker_config.hpp. Bad input
// (encoding, size, oversize, NaN detections, time going backwards) is dropped and counted, never
// fatal.
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <sextant/ball_detections_t.hpp>
#include <sextant/image_t.hpp>
#include <sextant/runtime/daemon.hpp>
#include <sextant/track_state_t.hpp>
#include <string>
#include <vector>

#include "sextant/ball_detector/ball_detector.hpp"
#include "sextant/io/color_model_file.hpp"
#include "sextant/kalman/ball_tracker.hpp"
#include "sextant/tracker/frame_input.hpp"
#include "sextant/tracker/tracker_config.hpp"

namespace bd = sextant::ball_detector;
namespace sk = sextant::kalman;
namespace rt = sextant::runtime;

namespace {

struct Counters {
  long frames = 0, decoded = 0, detections = 0, frames_with_detection = 0, ext_messages = 0;
  long updates = 0, tracks_started = 0, confirmed_frames = 0, coasting_frames = 0, reacquired = 0;
  long lost_unconfirmed = 0, lost_coast_time = 0, lost_covariance = 0, lost_left_image = 0;
  long bad_encoding = 0, bad_size = 0, oversize = 0, decode_failed = 0, backwards = 0,
       bad_detections = 0, truncated_detections = 0;
  double nis_sum = 0.0, nis_last = 0.0;
};

const char* status_name(std::int8_t s) {
  switch (s) {
    case sextant::track_state_t::STATUS_TENTATIVE:
      return "tentative";
    case sextant::track_state_t::STATUS_CONFIRMED:
      return "confirmed";
    case sextant::track_state_t::STATUS_COASTING:
      return "coasting";
    case sextant::track_state_t::STATUS_LOST:
      return "lost";
    default:
      return "none";
  }
}

}  // namespace

int main(int argc, char** argv) {
  sextant::tracker::TrackerConfig cfg;
  sextant::io::ParamTable p;
  p.add_optional_channel("camera_in",
                         "camera images (sextant::image_t: RGB8, BGR8, PNG, JPEG); \"\" = off",
                         &cfg.camera_in);
  p.add_optional_channel("detections_in",
                         "external ball detections (sextant::ball_detections_t); \"\" = off",
                         &cfg.detections_in);
  p.add_channel("detections_out", "detections found in camera images (sextant::ball_detections_t)",
                &cfg.detections_out);
  p.add_channel("track_out", "track state (sextant::track_state_t), one per accepted frame",
                &cfg.track_out);
  p.add("model", "colour model file written by sextant-train-color (required with camera_in)",
        &cfg.model);
  p.add("max_width", "largest image accepted [px]; buffers are sized for it at start",
        &cfg.detector.max_width, 1, 8192);
  p.add("max_height", "largest image accepted [px]", &cfg.detector.max_height, 1, 8192);
  p.add("lut_bits", "colour LUT bits per channel (6: 64^3 bins, 1 MiB)", &cfg.detector.lut_bits, 1,
        8);
  p.add("open_radius", "morphological opening radius [px]", &cfg.detector.open_radius, 0, 16);
  p.add("close_radius", "morphological closing radius [px]", &cfg.detector.close_radius, 0, 16);
  p.add("min_area", "smallest blob kept [px]", &cfg.detector.min_area, 1, 1 << 24);
  p.add("max_detections", "detections per frame (largest first)", &cfg.detector.max_detections, 1,
        64);
  p.add("process_noise", "white-noise acceleration PSD [px^2/s^3]", &cfg.tracker.process_noise,
        1e-12, 1e12);
  p.add("measurement_sigma", "detection standard deviation [px]", &cfg.tracker.measurement_sigma,
        1e-6, 1e6);
  p.add("initial_velocity_sigma", "velocity sigma of a new track [px/s]",
        &cfg.tracker.initial_velocity_sigma, 1e-6, 1e9);
  p.add("gate_probability", "chi2(2) NIS gate probability (0.9997 -> gate 16.2)",
        &cfg.tracker.gate_probability, 0.5, 0.999999999);
  p.add("confirm_hits", "accepted updates before a track is confirmed", &cfg.tracker.confirm_hits,
        1, 1000);
  p.add("max_coast_s", "longest coast without updates before the track is lost [s]",
        &cfg.tracker.max_coast_s, 1e-3, 3600.0);
  p.add("max_position_sigma", "position sigma beyond which a coasting track is lost [px]",
        &cfg.tracker.max_position_sigma, 1e-3, 1e9);
  p.add("manoeuvre-process-noise",
        "IMM manoeuvre mode: acceleration PSD [px^2/s^3]; 0 with manoeuvre-position-psd 0 = single "
        "filter",
        &cfg.tracker.manoeuvre_process_noise, 0.0, 1e15);
  p.add("manoeuvre-position-psd", "IMM manoeuvre mode: position white-noise PSD [px^2/s]",
        &cfg.tracker.manoeuvre_position_psd, 0.0, 1e12);
  p.add("manoeuvre-onset-rate", "IMM quiet -> manoeuvre switching rate [1/s]",
        &cfg.tracker.manoeuvre_onset_rate, 1e-6, 1e6);
  p.add("manoeuvre-end-rate", "IMM manoeuvre -> quiet switching rate [1/s]",
        &cfg.tracker.manoeuvre_end_rate, 1e-6, 1e6);
  p.add("gate-per-mode",
        "IMM: gate on each mode's predicted measurement (else on their moment-matched prior)",
        &cfg.tracker.gate_per_mode);
  p.add("lookahead", "time ahead of the frame for track_state_t.predicted [s]", &cfg.lookahead, 0.0,
        60.0);

  rt::Daemon daemon("tracker", p);
  daemon.set_description(
      "Ball tracker: colour-LUT ball detection on camera images and a constant-velocity Kalman "
      "track (pixel units; a two-mode IMM of a quiet and a manoeuvre mode). Raw RGB8/BGR8 and PNG "
      "input are processed without heap allocation after "
      "warm-up; "
      "JPEG goes through cv::imdecode, which allocates on every frame (counted in "
      "steady_state_allocations). MONO8 and other encodings are dropped and counted.");
  bd::ColorModel model;
  auto validate = [&]() -> std::string {
    if (auto e = cfg.validate(); !e.empty()) return e;
    if (!cfg.camera_in.empty()) {
      if (auto e = sextant::io::read_color_model(cfg.model, model); !e.empty())
        return "model: " + e;
    }
    return "";
  };
  if (auto rc = daemon.configure(argc, argv, validate)) return *rc;

  std::unique_ptr<bd::BallDetector> detector;
  std::unique_ptr<sextant::tracker::FrameInput> input;
  if (!cfg.camera_in.empty()) {
    detector = std::make_unique<bd::BallDetector>(cfg.detector, model);
    input = std::make_unique<sextant::tracker::FrameInput>(cfg.detector.max_width,
                                                           cfg.detector.max_height);
  }
  sk::BallTracker tracker(cfg.tracker);
  const auto max_det = static_cast<std::size_t>(cfg.detector.max_detections);
  std::vector<bd::Detection> dets(max_det);
  std::vector<Eigen::Vector2d> z(max_det);
  Counters n;
  std::int64_t last_utime = std::numeric_limits<std::int64_t>::min();
  std::int32_t track_id = 0, hits = 0, misses = 0;
  std::int8_t track_status = sextant::track_state_t::STATUS_NONE;

  sextant::ball_detections_t det_out{};
  det_out.detections.reserve(max_det);
  sextant::track_state_t track{};
  track.units = "px";
  track.lookahead = cfg.lookahead;
  auto det_pub = daemon.publisher<sextant::ball_detections_t>(cfg.detections_out);
  auto track_pub = daemon.publisher<sextant::track_state_t>(cfg.track_out);

  // Fills and publishes `track` from filter state x, p (have = a track exists).
  auto publish_track = [&](std::int64_t utime, const std::string& frame, const sk::CvState& x,
                           const sk::CvMatrix& pc, const sk::CvState& xa, const sk::CvMatrix& pa,
                           bool have) {
    track.utime = utime;
    track.frame = frame;  // copy-assign keeps capacity
    track.track_id = track_id;
    track.status = track_status;
    track.hits = have ? hits : 0;
    track.misses = have ? misses : 0;
    for (int i = 0; i < 4; ++i) {
      track.state[i] = have ? x(i) : 0.0;
      for (int j = 0; j < 4; ++j) track.cov[4 * i + j] = have ? pc(i, j) : 0.0;
    }
    for (int i = 0; i < 2; ++i) {
      track.predicted[i] = have ? xa(i) : 0.0;
      for (int j = 0; j < 2; ++j) track.predicted_cov[2 * i + j] = have ? pa(i, j) : 0.0;
    }
    track_pub.publish(track);
  };

  // One tracker step on `count` positions in z, then the track message(s): a track that ends is
  // published once as LOST with its reason and last state; a track started in the same step
  // follows in a second message of the same utime.
  auto step = [&](std::int64_t utime, const std::string& frame, std::size_t count, int width,
                  int height) {
    if (width > 0 && height > 0) tracker.set_region({0.0, 0.0}, {double(width), double(height)});
    const sk::TrackStepResult r =
        tracker.step(utime, std::span<const Eigen::Vector2d>(z.data(), count));
    if (r.lost) {
      ++misses;
      track_status = sextant::track_state_t::STATUS_LOST;
      switch (r.loss_reason) {
        case sk::LossReason::kUnconfirmed:
          track.reason = sextant::track_state_t::REASON_UNCONFIRMED;
          ++n.lost_unconfirmed;
          break;
        case sk::LossReason::kCoastTime:
          track.reason = sextant::track_state_t::REASON_COAST_TIME;
          ++n.lost_coast_time;
          break;
        case sk::LossReason::kCovariance:
          track.reason = sextant::track_state_t::REASON_COVARIANCE;
          ++n.lost_covariance;
          break;
        default:
          track.reason = sextant::track_state_t::REASON_LEFT_IMAGE;
          ++n.lost_left_image;
          break;
      }
      track.nis = 0.0;
      const sk::CvState& x = tracker.lost_filter().state();
      const sk::CvMatrix& pc = tracker.lost_filter().covariance();
      // The lost track's own extrapolation (constant velocity): state and covariance F P F^T + Q.
      const double la = cfg.lookahead;
      sk::CvState xa = x;
      xa.head<2>() += la * x.tail<2>();
      sk::CvMatrix f = sk::CvMatrix::Identity();
      f(0, 2) = f(1, 3) = la;
      const sk::CvMatrix pa =
          f * pc * f.transpose() + sk::cv_process_noise(la, cfg.tracker.process_noise);
      publish_track(utime, frame, x, pc, xa, pa, true);
      track.reason = sextant::track_state_t::REASON_NONE;
      if (!r.started) return;
    }
    if (r.started) {
      ++track_id;
      ++n.tracks_started;
      hits = 1;
      misses = 0;
    } else if (r.used_detection >= 0) {
      ++hits;
      misses = 0;
      ++n.updates;
      n.reacquired += r.reacquired;
      n.nis_last = r.nis;
      n.nis_sum += r.nis;
    } else {
      ++misses;
    }
    switch (r.status) {
      case sk::TrackStatus::kNone:
        track_status = sextant::track_state_t::STATUS_NONE;
        break;
      case sk::TrackStatus::kTentative:
        track_status = sextant::track_state_t::STATUS_TENTATIVE;
        break;
      case sk::TrackStatus::kConfirmed:
        track_status = sextant::track_state_t::STATUS_CONFIRMED;
        ++n.confirmed_frames;
        break;
      case sk::TrackStatus::kCoasting:
        track_status = sextant::track_state_t::STATUS_COASTING;
        ++n.coasting_frames;
        break;
    }
    track.nis = (!r.started && r.used_detection >= 0) ? r.nis : 0.0;
    sk::CvState xa;
    sk::CvMatrix pa;
    tracker.predict_ahead(cfg.lookahead, xa, pa);
    publish_track(utime, frame, tracker.filter().state(), tracker.filter().covariance(), xa, pa,
                  track_status != sextant::track_state_t::STATUS_NONE);
  };

  // A clock step the runtime confirmed on the image or detection input (runtime/time_guard.hpp):
  // the track cannot be predicted across it; the next frame starts a new one.
  daemon.on_time_jump([&](const rt::TimeJump& j) {
    if (j.channel != cfg.camera_in && j.channel != cfg.detections_in) return;
    last_utime = std::numeric_limits<std::int64_t>::min();
    tracker.restart_time();
  });

  if (!cfg.camera_in.empty()) {
    daemon.subscribe<sextant::image_t>(
        cfg.camera_in, [&](const sextant::image_t& img) -> rt::Outcome {
          ++n.frames;
          if (img.utime <= last_utime) {
            ++n.backwards;
            daemon.report_error("camera_in: image utime not after the previous input");
            return rt::Outcome::kDropped;
          }
          bd::ImageView view;
          const sextant::tracker::FrameStatus fs = input->convert(img, view);
          if (fs != sextant::tracker::FrameStatus::kOk) {
            switch (fs) {
              case sextant::tracker::FrameStatus::kBadEncoding:
                ++n.bad_encoding;
                break;
              case sextant::tracker::FrameStatus::kBadSize:
                ++n.bad_size;
                break;
              case sextant::tracker::FrameStatus::kTooLarge:
                ++n.oversize;
                break;
              default:
                ++n.decode_failed;
                break;
            }
            daemon.report_error(sextant::tracker::frame_status_name(fs));
            return rt::Outcome::kDropped;
          }
          if (img.encoding == sextant::image_t::ENCODING_PNG ||
              img.encoding == sextant::image_t::ENCODING_JPEG)
            ++n.decoded;
          const bd::DetectResult res = detector->detect(view, dets);
          if (res.status != bd::DetectStatus::kOk) {  // unreachable after convert(); counted anyway
            ++n.bad_size;
            daemon.report_error(bd::detect_status_name(res.status));
            return rt::Outcome::kDropped;
          }
          last_utime = img.utime;
          const auto count = static_cast<std::size_t>(res.count);
          det_out.utime = img.utime;
          det_out.frame = img.frame;
          det_out.image_width = view.width;
          det_out.image_height = view.height;
          det_out.ndetections = res.count;
          det_out.detections.resize(count);
          for (std::size_t k = 0; k < count; ++k) {
            const bd::Detection& d = dets[k];
            auto& o = det_out.detections[k];
            o.u = static_cast<float>(d.u);
            o.v = static_cast<float>(d.v);
            o.radius = static_cast<float>(d.radius);
            o.area = static_cast<float>(d.area);
            o.score = static_cast<float>(d.score);
            z[k] = Eigen::Vector2d(d.u, d.v);
          }
          n.detections += res.count;
          if (res.count > 0) ++n.frames_with_detection;
          det_pub.publish(det_out);
          step(img.utime, img.frame, count, view.width, view.height);
          return rt::Outcome::kProcessed;
        });
  }
  if (!cfg.detections_in.empty()) {
    daemon.subscribe<sextant::ball_detections_t>(
        cfg.detections_in, [&](const sextant::ball_detections_t& m) -> rt::Outcome {
          ++n.ext_messages;
          if (m.utime <= last_utime) {
            ++n.backwards;
            daemon.report_error("detections_in: utime not after the previous input");
            return rt::Outcome::kDropped;
          }
          for (const auto& d : m.detections) {
            if (!std::isfinite(d.u) || !std::isfinite(d.v)) {
              ++n.bad_detections;
              daemon.report_error("detections_in: non-finite detection position");
              return rt::Outcome::kDropped;
            }
          }
          std::size_t count = m.detections.size();
          if (count > max_det) {
            ++n.truncated_detections;  // best first: keep the first max_detections
            count = max_det;
          }
          for (std::size_t k = 0; k < count; ++k)
            z[k] = Eigen::Vector2d(m.detections[k].u, m.detections[k].v);
          last_utime = m.utime;
          step(m.utime, m.frame, count, m.image_width, m.image_height);
          return rt::Outcome::kProcessed;
        });
  }

  daemon.set_detail([&](std::string& d) {
    char buf[1024];
    std::snprintf(
        buf, sizeof buf,
        "frames=%ld decoded=%ld detections=%ld frames_with_detection=%ld ext_messages=%ld "
        "track=%s track_id=%d tracks_started=%ld confirmed_frames=%ld coasting_frames=%ld "
        "reacquired=%ld "
        "lost_unconfirmed=%ld lost_coast_time=%ld lost_covariance=%ld lost_left_image=%ld "
        "updates=%ld nis_last=%.4f "
        "nis_mean=%.4f bad_encoding=%ld bad_size=%ld oversize=%ld decode_failed=%ld backwards=%ld "
        "bad_detections=%ld truncated_detections=%ld",
        n.frames, n.decoded, n.detections, n.frames_with_detection, n.ext_messages,
        status_name(track_status), track_id, n.tracks_started, n.confirmed_frames,
        n.coasting_frames, n.reacquired, n.lost_unconfirmed, n.lost_coast_time, n.lost_covariance,
        n.lost_left_image, n.updates, n.nis_last,
        n.updates > 0 ? n.nis_sum / static_cast<double>(n.updates) : 0.0, n.bad_encoding,
        n.bad_size, n.oversize, n.decode_failed, n.backwards, n.bad_detections,
        n.truncated_detections);
    d += buf;
  });
  return daemon.run();
}
