// tracker: camera images -> ball detections -> constant-velocity Kalman track.
// Subscribes sextant::image_t on camera_in (RGB8/BGR8 raw, PNG, JPEG) and, optionally,
// sextant::ball_detections_t on detections_in (detectors running elsewhere); runs
// sextant::ball_detector (LUT colour model, morphology, blobs) and sextant::kalman::BallTracker
// (Joseph-form update, NIS gate, track lifecycle); publishes ball_detections_t on detections_out
// and track_state_t on track_out for every accepted frame, and its status (detail: counters,
// track, NIS, drops). Bad input (encoding, size, oversize, NaN detections, time going
// backwards) is dropped and counted, never fatal.
#include <sextant/ball_detections_t.hpp>
#include <sextant/image_t.hpp>
#include <sextant/runtime/daemon.hpp>
#include <sextant/track_state_t.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "sextant/ball_detector/ball_detector.hpp"
#include "sextant/color_training/color_model_file.hpp"
#include "sextant/kalman/ball_tracker.hpp"
#include "sextant/tracker/frame_input.hpp"

namespace bd = sextant::ball_detector;
namespace sk = sextant::kalman;
namespace rt = sextant::runtime;

namespace {

bool channel_ok(const std::string& s) {  // the runtime's rule: characters that match themselves
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '/' || c == ':';
    if (!ok) return false;
  }
  return true;
}

struct Config {
  std::string camera_in = "CAMERA";         // log player's image-folder channel; "" = off
  std::string detections_in;                // external detector's channel; "" = off
  std::string detections_out = "BALL_DETECTIONS";
  std::string track_out = "BALL_TRACK";
  std::string model;                        // colour model file (sextant-train-color)
  double lookahead = 0.1;                   // [s] ~3 frames at 30 Hz: what a controller needs
  bd::BallDetectorConfig detector;
  sk::BallTrackerConfig tracker;

  Config() {
    // Smallest blob: the w2/training6 ball is ~2.5 px in radius in its first frames (~20 px,
    // fewer after the 3x3 opening); 4 keeps it (91/91 frames detected, tools/color_training).
    detector.min_area = 4;
    // Pixel-space noise (the core's defaults are metric): q = 20000 px^2/s^3 and sigma = 2 px
    // give mean NIS 1.6 with 90/90 updates gated in on w2/training6 (tools/track_render --help).
    tracker.process_noise = 20000.0;
    tracker.measurement_sigma = 2.0;
    tracker.measurement_sigma_range_coeff = 0.0;  // pixel detections: no range growth
    tracker.initial_velocity_sigma = 100.0;       // [px/s] the ball crosses 160 px in ~1-3 s
    tracker.max_position_sigma = 30.0;            // [px] a fifth of the frame width
  }

  std::string validate() const {
    if (camera_in.empty() && detections_in.empty()) return "camera_in: camera_in and detections_in are both off";
    if (!channel_ok(camera_in)) return "camera_in: not a channel name";
    if (!channel_ok(detections_in)) return "detections_in: not a channel name";
    if (!detections_in.empty() && detections_in == detections_out)
      return "detections_in: must differ from detections_out (it would read its own output)";
    if (detections_out == track_out) return "track_out: must differ from detections_out";
    if (!camera_in.empty() && model.empty()) return "model: required when camera_in is set (see sextant-train-color)";
    if (!(lookahead >= 0.0)) return "lookahead: must be >= 0";
    if (auto e = detector.validate(); !e.empty()) return "detector: " + e;
    if (auto e = tracker.validate(); !e.empty()) return "tracker: " + e;
    return "";
  }
};

struct Counters {
  long frames = 0, decoded = 0, detections = 0, frames_with_detection = 0, ext_messages = 0;
  long updates = 0, tracks_started = 0, confirmed_frames = 0;
  long bad_encoding = 0, bad_size = 0, oversize = 0, decode_failed = 0, backwards = 0, bad_detections = 0,
       truncated_detections = 0;
  double nis_sum = 0.0, nis_last = 0.0;
};

const char* status_name(std::int8_t s) {
  switch (s) {
    case sextant::track_state_t::STATUS_TENTATIVE: return "tentative";
    case sextant::track_state_t::STATUS_CONFIRMED: return "confirmed";
    case sextant::track_state_t::STATUS_COASTING: return "coasting";
    case sextant::track_state_t::STATUS_LOST: return "lost";
    default: return "none";
  }
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  rt::ParamTable p;
  p.add("camera_in", "camera images (sextant::image_t: RGB8, BGR8, PNG, JPEG); \"\" = off", &cfg.camera_in);
  p.add("detections_in", "external ball detections (sextant::ball_detections_t); \"\" = off", &cfg.detections_in);
  p.add_channel("detections_out", "detections found in camera images (sextant::ball_detections_t)", &cfg.detections_out);
  p.add_channel("track_out", "track state (sextant::track_state_t), one per accepted frame", &cfg.track_out);
  p.add("model", "colour model file written by sextant-train-color (required with camera_in)", &cfg.model);
  p.add("max_width", "largest image accepted [px]; buffers are sized for it at start", &cfg.detector.max_width, 1, 8192);
  p.add("max_height", "largest image accepted [px]", &cfg.detector.max_height, 1, 8192);
  p.add("lut_bits", "colour LUT bits per channel (6: 64^3 bins, 1 MiB)", &cfg.detector.lut_bits, 1, 8);
  p.add("open_radius", "morphological opening radius [px]", &cfg.detector.open_radius, 0, 16);
  p.add("close_radius", "morphological closing radius [px]", &cfg.detector.close_radius, 0, 16);
  p.add("min_area", "smallest blob kept [px]", &cfg.detector.min_area, 1, 1 << 24);
  p.add("max_detections", "detections per frame (largest first)", &cfg.detector.max_detections, 1, 64);
  p.add("process_noise", "white-noise acceleration PSD [px^2/s^3]", &cfg.tracker.process_noise, 1e-12, 1e12);
  p.add("measurement_sigma", "detection standard deviation [px]", &cfg.tracker.measurement_sigma, 1e-6, 1e6);
  p.add("initial_velocity_sigma", "velocity sigma of a new track [px/s]", &cfg.tracker.initial_velocity_sigma, 1e-6, 1e9);
  p.add("gate_probability", "chi2(2) NIS gate probability (0.9997 -> gate 16.2)", &cfg.tracker.gate_probability, 0.5, 0.999999999);
  p.add("confirm_hits", "accepted updates before a track is confirmed", &cfg.tracker.confirm_hits, 1, 1000);
  p.add("max_coast_s", "longest coast without updates before the track is lost [s]", &cfg.tracker.max_coast_s, 1e-3, 3600.0);
  p.add("max_position_sigma", "position sigma beyond which a coasting track is lost [px]", &cfg.tracker.max_position_sigma, 1e-3, 1e9);
  p.add("lookahead", "time ahead of the frame for track_state_t.predicted [s]", &cfg.lookahead, 0.0, 60.0);

  rt::Daemon daemon("tracker", p);
  daemon.set_description(
      "Ball tracker: colour-LUT ball detection on camera images and a constant-velocity Kalman track "
      "(pixel units). Raw RGB8/BGR8 and PNG input are processed without heap allocation after warm-up; "
      "JPEG goes through cv::imdecode, which allocates on every frame (counted in "
      "steady_state_allocations). MONO8 and other encodings are dropped and counted.");
  bd::ColorModel model;
  auto validate = [&]() -> std::string {
    if (auto e = cfg.validate(); !e.empty()) return e;
    if (!cfg.camera_in.empty()) {
      if (auto e = sextant::color_training::read_color_model(cfg.model, model); !e.empty()) return "model: " + e;
    }
    return "";
  };
  if (auto rc = daemon.configure(argc, argv, validate)) return *rc;

  std::unique_ptr<bd::BallDetector> detector;
  std::unique_ptr<sextant::tracker::FrameInput> input;
  if (!cfg.camera_in.empty()) {
    detector = std::make_unique<bd::BallDetector>(cfg.detector, model);
    input = std::make_unique<sextant::tracker::FrameInput>(cfg.detector.max_width, cfg.detector.max_height);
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

  // One tracker step on `count` positions in z, then the track message.
  auto step = [&](std::int64_t utime, const std::string& frame, std::size_t count) {
    const sk::TrackStepResult r = tracker.step(utime, std::span<const Eigen::Vector2d>(z.data(), count));
    if (r.started) {
      ++track_id;
      ++n.tracks_started;
      hits = 1;
      misses = 0;
    } else if (r.used_detection >= 0) {
      ++hits;
      misses = 0;
      ++n.updates;
      n.nis_last = r.nis;
      n.nis_sum += r.nis;
    } else {
      ++misses;
    }
    switch (r.status) {
      case sk::TrackStatus::kNone:
        track_status = r.lost ? sextant::track_state_t::STATUS_LOST : sextant::track_state_t::STATUS_NONE;
        break;
      case sk::TrackStatus::kTentative: track_status = sextant::track_state_t::STATUS_TENTATIVE; break;
      case sk::TrackStatus::kConfirmed:
        track_status = r.used_detection >= 0 ? sextant::track_state_t::STATUS_CONFIRMED
                                             : sextant::track_state_t::STATUS_COASTING;
        ++n.confirmed_frames;
        break;
    }
    track.utime = utime;
    track.frame = frame;  // copy-assign keeps capacity
    track.track_id = track_id;
    track.status = track_status;
    const bool have = track_status != sextant::track_state_t::STATUS_NONE;
    track.hits = have ? hits : 0;
    track.misses = have ? misses : 0;
    track.nis = (!r.started && r.used_detection >= 0) ? r.nis : 0.0;
    const sk::CvState& x = tracker.filter().state();
    const sk::CvMatrix& pc = tracker.filter().covariance();
    sk::CvState xa;
    sk::CvMatrix pa;
    tracker.predict_ahead(cfg.lookahead, xa, pa);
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

  if (!cfg.camera_in.empty()) {
    daemon.subscribe<sextant::image_t>(cfg.camera_in, [&](const sextant::image_t& img) -> rt::Outcome {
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
          case sextant::tracker::FrameStatus::kBadEncoding: ++n.bad_encoding; break;
          case sextant::tracker::FrameStatus::kBadSize: ++n.bad_size; break;
          case sextant::tracker::FrameStatus::kTooLarge: ++n.oversize; break;
          default: ++n.decode_failed; break;
        }
        daemon.report_error(sextant::tracker::frame_status_name(fs));
        return rt::Outcome::kDropped;
      }
      if (img.encoding == sextant::image_t::ENCODING_PNG || img.encoding == sextant::image_t::ENCODING_JPEG) ++n.decoded;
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
      step(img.utime, img.frame, count);
      return rt::Outcome::kProcessed;
    });
  }
  if (!cfg.detections_in.empty()) {
    daemon.subscribe<sextant::ball_detections_t>(cfg.detections_in,
        [&](const sextant::ball_detections_t& m) -> rt::Outcome {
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
          for (std::size_t k = 0; k < count; ++k) z[k] = Eigen::Vector2d(m.detections[k].u, m.detections[k].v);
          last_utime = m.utime;
          step(m.utime, m.frame, count);
          return rt::Outcome::kProcessed;
        });
  }

  daemon.set_detail([&](std::string& d) {
    char buf[768];
    std::snprintf(buf, sizeof buf,
                  "frames=%ld decoded=%ld detections=%ld frames_with_detection=%ld ext_messages=%ld "
                  "track=%s track_id=%d tracks_started=%ld confirmed_frames=%ld updates=%ld nis_last=%.4f "
                  "nis_mean=%.4f bad_encoding=%ld bad_size=%ld oversize=%ld decode_failed=%ld backwards=%ld "
                  "bad_detections=%ld truncated_detections=%ld",
                  n.frames, n.decoded, n.detections, n.frames_with_detection, n.ext_messages,
                  status_name(track_status), track_id, n.tracks_started, n.confirmed_frames, n.updates, n.nis_last,
                  n.updates > 0 ? n.nis_sum / static_cast<double>(n.updates) : 0.0, n.bad_encoding, n.bad_size,
                  n.oversize, n.decode_failed, n.backwards, n.bad_detections, n.truncated_detections);
    d += buf;
  });
  return daemon.run();
}
