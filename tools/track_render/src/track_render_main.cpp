// sextant-track-render: runs the ball detector and tracker over a folder of frames (or reads the
// tracker daemon's output log) and draws the detection, the track and its covariance ellipse on
// each frame (PNG), plus an optional strip.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sextant/ball_detections_t.hpp>
#include <sextant/track_state_t.hpp>
#include <span>
#include <string>
#include <vector>

#include "plane_fit.hpp"
#include "sextant/ball_detector/ball_detector.hpp"
#include "sextant/io/color_model_file.hpp"
#include "sextant/io/params.hpp"
#include "sextant/kalman/ball_tracker.hpp"
#include "sextant/map_picture/map_picture.hpp"

namespace sb = sextant::ball_detector;
namespace sk = sextant::kalman;
namespace fs = std::filesystem;

namespace {

// What the overlay's marks mean (the colours drawn below).
const std::array<sextant::map_picture::LegendEntry, 4> kOverlayLegend = {
    sextant::map_picture::LegendEntry{"detection", cv::Scalar(0, 255, 0), true},
    sextant::map_picture::LegendEntry{"track", cv::Scalar(0, 0, 255)},
    sextant::map_picture::LegendEntry{"95 % ellipse", cv::Scalar(0, 255, 255), true},
    sextant::map_picture::LegendEntry{"predicted", cv::Scalar(255, 0, 255), true}};

// Command line; the tracker values are used when the cores run here (no --log).
struct Options {
  std::string model, log, frames, out, ball_csv, strip;
  std::string detections_channel = "BALL_DETECTIONS", track_channel = "BALL_TRACK";
  double scale = 4, fps = 30, q = 20000, sigma = 2.0, lookahead = 0.1;
  int min_area = 8, lut_bits = 6;
};

const char* kAbout =
    R"(Detects the ball in every --frames DIR/*.png (sorted by name) with the colour model, tracks it
with the constant-velocity Kalman filter (pixel units) -- or, with --log, takes the detections
(--detections-channel) and track (--track-channel) the tracker daemon published for those frames
(the k-th message of each channel belongs to the k-th frame; counts must match; a LOST track
message followed by a new track's at the same utime counts once, as the new track; the detector
and tracker options are then unused) -- and writes --out DIR/<frame>.png with
  green circle + cross: the detection (equivalent radius, centroid)
  red dot:              the filtered track position
  yellow ellipse:       the 95% position covariance ellipse of the track (chi2(2) = 5.99)
  magenta line:         the predicted position --lookahead seconds ahead
Give --model or --log, and --frames and --out. Prints one line per frame and a summary (frames
with a detection). Exit status: 0 ok, 1 bad input, 2 usage error.)";

[[noreturn]] void fail(const std::string& m, int code = 1) {
  std::fprintf(stderr, "sextant-track-render: %s\n", m.c_str());
  std::exit(code);
}

struct Row {
  double t, x, y;
};

std::vector<Row> read_ball_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path + ": cannot open");
  std::string line;
  std::getline(in, line);
  std::vector<Row> rows;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    Row r{};
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf", &r.t, &r.x, &r.y) != 3 ||
        !std::isfinite(r.t + r.x + r.y))
      fail(path + ":" + std::to_string(n) + ": expected t,x,y");
    rows.push_back(r);
  }
  if (rows.empty()) fail(path + ": no rows");
  return rows;
}

// 95% ellipse of a 2x2 covariance. Eigenvalues of [a b; b d] in closed form:
// l = (a + d)/2 +- sqrt(((a - d)/2)^2 + b^2); major axis at angle atan2(2b, a - d)/2.
void draw_ellipse(cv::Mat& img, const Eigen::Vector2d& c, const Eigen::Matrix2d& p, double scale) {
  const double a = p(0, 0), b = 0.5 * (p(0, 1) + p(1, 0)), d = p(1, 1);
  const double mid = 0.5 * (a + d), rad = std::hypot(0.5 * (a - d), b);
  const double l1 = std::max(mid + rad, 0.0), l2 = std::max(mid - rad, 0.0);
  const double k = 5.991;  // chi2(2) 95%
  const double angle = 0.5 * std::atan2(2.0 * b, a - d) * 180.0 / M_PI;
  cv::ellipse(img, cv::Point2d(c(0) * scale, c(1) * scale),
              cv::Size2d(std::sqrt(k * l1) * scale, std::sqrt(k * l2) * scale), angle, 0, 360,
              cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
}

// What one output frame shows: detections and the track (from the cores or from a log).
struct FrameDraw {
  int count = 0;
  std::array<sb::Detection, 8> dets{};
  const char* status = "none";
  bool have_track = false;
  Eigen::Vector2d x = Eigen::Vector2d::Zero(), ahead = Eigen::Vector2d::Zero();
  Eigen::Matrix2d p = Eigen::Matrix2d::Zero();
  double nis = 0.0;
};

const char* track_status_name(std::int8_t s) {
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

// The daemon's detections and tracks, one per frame in log order.
std::vector<FrameDraw> read_tracker_log(const std::string& path, const std::string& det_ch,
                                        const std::string& trk_ch, std::size_t frames) {
  lcm::LogFile log(path, "r");
  if (!log.good()) fail(path + ": cannot open LCM log");
  std::vector<FrameDraw> dets, tracks;
  std::int64_t last_track_utime = 0;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel == det_ch) {
      sextant::ball_detections_t m;
      if (m.decode(e->data, 0, e->datalen) != e->datalen)
        fail(path + ": undecodable " + det_ch + " event " + std::to_string(e->eventnum));
      FrameDraw f;
      f.count = std::min<int>(m.ndetections, static_cast<int>(f.dets.size()));
      for (int k = 0; k < f.count; ++k) {
        const auto& d = m.detections[static_cast<std::size_t>(k)];
        f.dets[static_cast<std::size_t>(k)].u = d.u;
        f.dets[static_cast<std::size_t>(k)].v = d.v;
        f.dets[static_cast<std::size_t>(k)].radius = d.radius;
        f.dets[static_cast<std::size_t>(k)].area = d.area;
        f.dets[static_cast<std::size_t>(k)].score = d.score;
      }
      dets.push_back(f);
    } else if (e->channel == trk_ch) {
      sextant::track_state_t m;
      if (m.decode(e->data, 0, e->datalen) != e->datalen)
        fail(path + ": undecodable " + trk_ch + " event " + std::to_string(e->eventnum));
      FrameDraw f;
      f.status = track_status_name(m.status);
      f.have_track = m.status != sextant::track_state_t::STATUS_NONE &&
                     m.status != sextant::track_state_t::STATUS_LOST;
      f.x = {m.state[0], m.state[1]};
      f.p << m.cov[0], m.cov[1], m.cov[4], m.cov[5];
      f.ahead = {m.predicted[0], m.predicted[1]};
      f.nis = m.nis;
      if (!tracks.empty() && m.utime == last_track_utime)
        tracks.back() = f;  // a lost track's last message, then the next track's
      else
        tracks.push_back(f);
      last_track_utime = m.utime;
    }
  }
  if (dets.size() != frames || tracks.size() != frames)
    fail(path + ": " + std::to_string(dets.size()) + " " + det_ch + " and " +
         std::to_string(tracks.size()) + " " + trk_ch + " messages for " + std::to_string(frames) +
         " frames (want one each per frame)");
  for (std::size_t i = 0; i < frames; ++i) {
    tracks[i].count = dets[i].count;
    tracks[i].dets = dets[i].dets;
  }
  return tracks;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  sextant::io::ParamTable p;
  p.add("model", "colour model file (sextant-train-color)", &o.model);
  p.add("log",
        "tracker daemon output log (lockstep --replay-out or lcm-logger); then the log's "
        "detections and track are drawn",
        &o.log);
  p.add_channel("detections_channel", "ball_detections_t channel in --log", &o.detections_channel);
  p.add_channel("track_channel", "track_state_t channel in --log", &o.track_channel);
  p.add("frames", "folder of *.png frames (required)", &o.frames);
  p.add("out", "output folder (required; made if missing)", &o.out);
  p.add("ball_csv",
        "course ball.csv (t, x, y): frame times, and when it has one row per frame a "
        "fitted affine and homography from pixel centroids to (x, y) with residuals",
        &o.ball_csv);
  p.add("strip", "also write a grid of up to 12 evenly spaced output frames to this PNG", &o.strip);
  p.add("scale", "output magnification", &o.scale, 1.0, 16.0);
  p.add("fps", "frame rate when --ball-csv gives no per-frame times [1/s]", &o.fps, 1e-6, 1e6);
  p.add("min_area", "smallest blob [px]", &o.min_area, 1, 1 << 24);
  p.add("lut_bits", "colour LUT bits per channel", &o.lut_bits, 1, 8);
  p.add("q", "tracker acceleration PSD [px^2/s^3]", &o.q, 1e-12, 1e12);
  p.add("sigma",
        "tracker measurement sigma [px] (at the defaults of --q and --sigma the mean NIS "
        "on w2/training6 is 1.6 and 90 of 90 updates pass the gate)",
        &o.sigma, 1e-6, 1e6);
  p.add("lookahead", "prediction look-ahead [s]", &o.lookahead, 0.0, 60.0);
  sextant::io::parse_command_line_or_exit(p, argc, argv, "sextant-track-render", kAbout);
  if ((o.model.empty() && o.log.empty()) || o.frames.empty() || o.out.empty())
    fail("command line: --model (or --log), --frames and --out are required (see --help)", 2);
  const std::string &model_path = o.model, &frames_dir = o.frames, &out_dir = o.out,
                    &ball_csv = o.ball_csv, &strip = o.strip, &log_path = o.log;
  const double scale = o.scale, fps = o.fps, lookahead = o.lookahead;

  sb::ColorModel model;
  if (log_path.empty()) {
    if (auto e = sextant::io::read_color_model(model_path, model); !e.empty()) fail(e);
  }
  std::vector<fs::path> frames;
  std::error_code ec;
  for (const auto& f : fs::directory_iterator(frames_dir, ec))
    if (f.path().extension() == ".png") frames.push_back(f.path());
  if (ec) fail(frames_dir + ": " + ec.message());
  if (frames.empty()) fail(frames_dir + ": no *.png frames");
  std::sort(frames.begin(), frames.end());
  std::vector<Row> rows;
  if (!ball_csv.empty()) rows = read_ball_csv(ball_csv);
  const bool rows_per_frame = !rows.empty() && rows.size() == frames.size();
  fs::create_directories(out_dir, ec);
  if (ec) fail(out_dir + ": " + ec.message());

  // Size the detector from the first frame.
  const cv::Mat first = cv::imread(frames[0].string(), cv::IMREAD_COLOR);
  if (first.empty()) fail(frames[0].string() + ": cannot read image");
  sb::BallDetectorConfig dcfg;
  dcfg.max_width = first.cols;
  dcfg.max_height = first.rows;
  dcfg.min_area = o.min_area;
  dcfg.lut_bits = o.lut_bits;
  if (auto e = dcfg.validate(); !e.empty()) fail("detector config: " + e, 2);
  std::vector<FrameDraw> logged;
  if (!log_path.empty())
    logged = read_tracker_log(log_path, o.detections_channel, o.track_channel, frames.size());
  std::optional<sb::BallDetector> det;
  if (log_path.empty()) det.emplace(dcfg, model);
  sk::BallTrackerConfig tcfg;
  tcfg.process_noise = o.q;
  tcfg.measurement_sigma = o.sigma;
  tcfg.measurement_sigma_range_coeff = 0.0;
  tcfg.initial_velocity_sigma = 100.0;
  tcfg.max_position_sigma = 30.0;
  if (auto e = tcfg.validate(); !e.empty()) fail("tracker config: " + e, 2);
  sk::BallTracker tracker(tcfg);

  std::vector<cv::Mat> outputs;
  std::vector<Eigen::Vector2d> uv, xy;
  int detected = 0;
  double nis_sum = 0;
  int nis_n = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const cv::Mat bgr = cv::imread(frames[i].string(), cv::IMREAD_COLOR);
    if (bgr.empty()) fail(frames[i].string() + ": cannot read image");
    if (bgr.cols > dcfg.max_width || bgr.rows > dcfg.max_height)
      fail(frames[i].string() + ": larger than the first frame");
    FrameDraw f;
    if (det) {
      std::span<sb::Detection> out_dets(f.dets.data(), 4);
      const auto r = det->detect(
          {bgr.data, bgr.cols, bgr.rows, static_cast<int>(bgr.step[0]), sb::PixelOrder::kBgr},
          out_dets);
      if (r.status != sb::DetectStatus::kOk)
        fail(frames[i].string() + ": " + sb::detect_status_name(r.status));
      f.count = r.count;
      std::array<Eigen::Vector2d, 4> z;
      for (int k = 0; k < r.count; ++k) z[k] = Eigen::Vector2d(f.dets[k].u, f.dets[k].v);
      const double t = rows_per_frame ? rows[i].t - rows[0].t : static_cast<double>(i) / fps;
      const auto step =
          tracker.step(std::llround(t * 1e6), std::span<const Eigen::Vector2d>(z.data(), r.count));
      if (tracker.status() != sk::TrackStatus::kNone) {
        f.status = tracker.status() == sk::TrackStatus::kConfirmed  ? "confirmed"
                   : tracker.status() == sk::TrackStatus::kCoasting ? "coasting"
                                                                    : "tentative";
        f.have_track = true;
        f.x = tracker.filter().state().head<2>();
        f.p = tracker.filter().covariance().topLeftCorner<2, 2>();
        sk::CvState xa;
        sk::CvMatrix pa;
        tracker.predict_ahead(lookahead, xa, pa);
        f.ahead = xa.head<2>();
      }
      f.nis = step.nis;
      if (std::isfinite(step.nis) && !step.started) {
        nis_sum += step.nis;
        ++nis_n;
      }
    } else {
      f = logged[i];
      if (f.nis > 0) {  // the daemon writes 0 when the frame had no update
        nis_sum += f.nis;
        ++nis_n;
      }
    }
    if (f.count > 0) {
      ++detected;
      if (rows_per_frame) {
        uv.emplace_back(f.dets[0].u, f.dets[0].v);
        xy.emplace_back(rows[i].x, rows[i].y);
      }
    }
    cv::Mat out;
    cv::resize(bgr, out, {}, scale, scale, cv::INTER_NEAREST);
    for (int k = 0; k < f.count; ++k) {
      const cv::Point2d c(f.dets[k].u * scale, f.dets[k].v * scale);
      const cv::Scalar col = k == 0 ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 128, 0);
      cv::circle(out, c, static_cast<int>(f.dets[k].radius * scale), col, 1, cv::LINE_AA);
      cv::drawMarker(out, c, col, cv::MARKER_CROSS, static_cast<int>(2 * scale), 1);
    }
    if (f.have_track) {
      draw_ellipse(out, f.x, f.p, scale);
      cv::circle(out, cv::Point2d(f.x(0) * scale, f.x(1) * scale), 2, cv::Scalar(0, 0, 255),
                 cv::FILLED, cv::LINE_AA);
      cv::line(out, cv::Point2d(f.x(0) * scale, f.x(1) * scale),
               cv::Point2d(f.ahead(0) * scale, f.ahead(1) * scale), cv::Scalar(255, 0, 255), 1,
               cv::LINE_AA);
    }
    char label[128];
    std::snprintf(label, sizeof label, "%s det=%d track=%s", frames[i].stem().string().c_str(),
                  f.count, f.status);
    cv::putText(out, label, {4, 14}, cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(255, 255, 255), 1);
    sextant::map_picture::draw_legend(out, kOverlayLegend);  // camera pixels: no metric scale bar
    const std::string out_path = (fs::path(out_dir) / frames[i].filename()).string();
    if (!cv::imwrite(out_path, out)) fail(out_path + ": cannot write");
    std::printf("%s detections=%d", frames[i].filename().string().c_str(), f.count);
    if (f.count > 0)
      std::printf(" u=%.2f v=%.2f r=%.2f area=%.0f score=%.2f", f.dets[0].u, f.dets[0].v,
                  f.dets[0].radius, f.dets[0].area, f.dets[0].score);
    std::printf(" track=%s", f.status);
    if (f.have_track) std::printf(" x=%.2f y=%.2f nis=%.3f", f.x(0), f.x(1), f.nis);
    std::printf("\n");
    if (!strip.empty()) outputs.push_back(out);
  }
  std::printf(
      "summary: %d of %zu frames with a detection (%.1f%%); mean NIS of accepted updates %.3f over "
      "%d\n",
      detected, frames.size(), 100.0 * detected / static_cast<double>(frames.size()),
      nis_n ? nis_sum / nis_n : 0.0, nis_n);
  if (rows_per_frame) {
    const auto a = sextant::track_render::fit_affine(uv, xy);
    const auto h = sextant::track_render::fit_homography(uv, xy);
    std::printf(
        "pixel centroid -> ball.csv (x, y) over %zu frames: affine RMS %.4f m (max %.4f); "
        "homography RMS %.4f m (max %.4f)\n",
        uv.size(), a.rms, a.max, h.rms, h.max);
  } else if (!rows.empty()) {
    std::printf("ball.csv has %zu rows for %zu frames: no per-frame correspondence, no plane fit\n",
                rows.size(), frames.size());
  }
  if (!strip.empty() && !outputs.empty()) {
    const std::size_t n = std::min<std::size_t>(12, outputs.size());
    std::vector<cv::Mat> tiles;
    for (std::size_t k = 0; k < n; ++k) {
      cv::Mat t;
      cv::resize(outputs[k * (outputs.size() - 1) / std::max<std::size_t>(1, n - 1)], t, {}, 0.5,
                 0.5, cv::INTER_AREA);
      tiles.push_back(t);
    }
    while (tiles.size() % 4) tiles.push_back(cv::Mat::zeros(tiles[0].size(), tiles[0].type()));
    std::vector<cv::Mat> rows_img;
    for (std::size_t k = 0; k < tiles.size(); k += 4) {
      cv::Mat row;
      cv::hconcat(std::vector<cv::Mat>(tiles.begin() + k, tiles.begin() + k + 4), row);
      rows_img.push_back(row);
    }
    cv::Mat grid;
    cv::vconcat(rows_img, grid);
    if (!cv::imwrite(strip, grid)) fail(strip + ": cannot write");
    std::printf("wrote strip %s\n", strip.c_str());
  }
  return 0;
}
