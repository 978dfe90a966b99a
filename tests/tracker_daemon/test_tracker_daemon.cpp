// tracker daemon end to end on ../shared/data/course/w2/training6:
//  * lockstep replay twice of the sextant-log-convert image log -> byte-identical output logs;
//  * every published detection and track equals the cores run in-process on the same frames
//    decoded by OpenCV (independent of the daemon's PNG decoder, LCM plumbing and bookkeeping);
//  * raw RGB8 and PNG logs of the same frames give the same tracks;
//  * bad input (encoding, size, oversize, garbage PNG, backwards time, NaN detections, truncated
//    payload) dropped and counted; zero steady-state allocations in the final status;
//  * live: sextant-logplayer -> udpm -> tracker -> lcm-logger inside `unshare -n`;
//  * detections_in streams: a track coasting out of the image is published LOST once with
//    REASON_LEFT_IMAGE; a missing, repeated or late frame keeps one track.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sextant/ball_detections_t.hpp>
#include <sextant/daemon_status_t.hpp>
#include <sextant/image_t.hpp>
#include <sextant/track_state_t.hpp>
#include <string>
#include <vector>

#include "../common/live_netns_script.hpp"
#include "sextant/ball_detector/ball_detector.hpp"
#include "sextant/io/color_model_file.hpp"
#include "sextant/kalman/ball_tracker.hpp"
#include "sextant/tracker/tracker_config.hpp"

namespace {
const std::string kData = std::string(SEXTANT_SHARED_DATA_DIR) + "/course/w2/training6";
const std::string kBin = SEXTANT_BINARY_DIR;
const std::string kTracker = kBin + "/daemons/tracker/sextant-tracker";
const std::string kTrain = kBin + "/tools/color_training/sextant-train-color";
const std::string kConvert = kBin + "/tools/logplayer/sextant-log-convert";
const std::string kPlayer = kBin + "/tools/logplayer/sextant-logplayer";
const std::string kRender = kBin + "/tools/track_render/sextant-track-render";
// The labelled circles of tools/color_training (image paths relative to the data folder).
const std::string kRegions =
    std::string(SEXTANT_SOURCE_DIR) + "/tools/color_training/labels/w2_training6_regions.csv";
// The parameters the tests pass to the daemon and to the in-process cores alike.
const std::string kArgs =
    " --min_area 4 --process_noise 20000 --measurement_sigma 2 --initial_velocity_sigma 100"
    " --max_position_sigma 30 --lookahead 0.1 --status_period 1";

struct Event {
  std::int64_t timestamp;
  std::string channel;
  std::vector<std::uint8_t> data;
};

std::vector<Event> read_log(const std::string& path) {
  std::vector<Event> out;
  lcm::LogFile log(path, "r");
  if (!log.good()) return out;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    const auto* d = static_cast<const std::uint8_t*>(e->data);
    out.push_back({e->timestamp, e->channel, std::vector<std::uint8_t>(d, d + e->datalen)});
  }
  return out;
}

template <class Msg>
std::vector<Msg> decode_all(const std::vector<Event>& ev, const std::string& channel) {
  std::vector<Msg> out;
  for (const auto& e : ev) {
    if (e.channel != channel) continue;
    Msg m;
    if (m.decode(e.data.data(), 0, static_cast<int>(e.data.size())) ==
        static_cast<int>(e.data.size()))
      out.push_back(m);
    else
      ADD_FAILURE() << "undecodable " << channel;
  }
  return out;
}

std::string read_text(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string out_dir() {
  const std::string d = std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// Trains the training6 colour model with the project's tool (RGB, as chosen in its README).
std::string train_model(const std::string& dir) {
  const std::string model = dir + "/model.txt";
  const std::string cmd = kTrain + " --regions " + kRegions + " --data-dir " +
                          SEXTANT_SHARED_DATA_DIR + " --recall 0.999 --color-space rgb --out " +
                          model + " > " + dir + "/train.txt 2>&1";
  return std::system(cmd.c_str()) == 0 ? model : "";
}

std::string missing_inputs() {
  for (const auto& p : {kData + "/ball.csv", kRegions, kTracker, kTrain, kConvert})
    if (!std::filesystem::exists(p)) return p;
  return "";
}

int run_tracker(const std::string& args, const std::string& log_txt) {
  return std::system((kTracker + kArgs + " " + args + " > " + log_txt + " 2>&1").c_str());
}

sextant::daemon_status_t last_status(const std::vector<Event>& ev) {
  auto all = decode_all<sextant::daemon_status_t>(ev, "SEXTANT_STATUS");
  return all.empty() ? sextant::daemon_status_t{} : all.back();
}

long detail_value(const std::string& detail, const std::string& key) {
  const auto p = detail.find(key + "=");
  if (p == std::string::npos) return -1;
  return std::strtol(detail.c_str() + p + key.size() + 1, nullptr, 10);
}

const sextant::channel_stats_t* channel(const sextant::daemon_status_t& s,
                                        const std::string& name) {
  for (const auto& c : s.channels)
    if (c.channel == name) return &c;
  return nullptr;
}
}  // namespace

TEST(TrackerDaemon, LockstepTwiceIsByteIdenticalAndEqualsTheCoresInProcess) {
  if (auto m = missing_inputs(); !m.empty()) GTEST_SKIP() << "missing " << m;
  const std::string dir = out_dir();
  const std::string model = train_model(dir);
  ASSERT_FALSE(model.empty()) << read_text(dir + "/train.txt");
  const std::string png_log = dir + "/t6.lcm", raw_log = dir + "/t6raw.lcm";
  ASSERT_EQ(std::system(
                (kConvert + " " + kData + " " + png_log + " > " + dir + "/conv.txt 2>&1").c_str()),
            0);
  ASSERT_EQ(std::system((kConvert + " --image-raw " + kData + " " + raw_log + " >> " + dir +
                         "/conv.txt 2>&1")
                            .c_str()),
            0);
  for (const char* run : {"a", "b"}) {
    ASSERT_EQ(run_tracker("--model " + model + " --replay_in " + png_log + " --replay_out " + dir +
                              "/out_" + run + ".lcm",
                          dir + "/run_" + run + ".txt"),
              0)
        << read_text(dir + "/run_" + run + ".txt");
  }
  const std::string a = read_text(dir + "/out_a.lcm");
  EXPECT_GT(a.size(), 91u * 200u);
  EXPECT_EQ(a, read_text(dir + "/out_b.lcm")) << "two lockstep runs differ";
  ASSERT_EQ(run_tracker("--model " + model + " --replay_in " + raw_log + " --replay_out " + dir +
                            "/out_raw.lcm",
                        dir + "/run_raw.txt"),
            0);

  const auto out = read_log(dir + "/out_a.lcm");
  const auto dets = decode_all<sextant::ball_detections_t>(out, "BALL_DETECTIONS");
  const auto tracks = decode_all<sextant::track_state_t>(out, "BALL_TRACK");
  const auto images = decode_all<sextant::image_t>(read_log(png_log), "CAMERA");
  ASSERT_EQ(images.size(), 91u);
  ASSERT_EQ(dets.size(), images.size());
  ASSERT_EQ(tracks.size(), images.size());
  // Raw RGB8 input: identical track payloads to the PNG input.
  const auto raw_out = read_log(dir + "/out_raw.lcm");
  std::vector<const Event*> t_png, t_raw;
  for (const auto& e : out)
    if (e.channel == "BALL_TRACK") t_png.push_back(&e);
  for (const auto& e : raw_out)
    if (e.channel == "BALL_TRACK") t_raw.push_back(&e);
  ASSERT_EQ(t_png.size(), t_raw.size());
  for (std::size_t i = 0; i < t_png.size(); ++i) EXPECT_EQ(t_png[i]->data, t_raw[i]->data) << i;

  // The cores in-process on OpenCV-decoded frames, same parameters.
  sextant::ball_detector::ColorModel cm;
  ASSERT_EQ(sextant::io::read_color_model(model, cm), "");
  sextant::ball_detector::BallDetectorConfig dc;
  dc.min_area = 4;
  sextant::ball_detector::BallDetector det(dc, cm);
  // The daemon's defaults (TrackerConfig) with kArgs applied.
  sextant::kalman::BallTrackerConfig tc = sextant::tracker::TrackerConfig().tracker;
  tc.process_noise = 20000;
  tc.measurement_sigma = 2;
  tc.initial_velocity_sigma = 100;
  tc.max_position_sigma = 30;
  sextant::kalman::BallTracker trk(tc);
  std::vector<std::filesystem::path> frames;
  for (const auto& e : std::filesystem::directory_iterator(kData + "/frames"))
    frames.push_back(e.path());
  std::sort(frames.begin(), frames.end());
  ASSERT_EQ(frames.size(), images.size());
  int detected = 0, confirmed = 0, nis_n = 0;
  double nis_sum = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const cv::Mat bgr = cv::imread(frames[i].string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(bgr.empty());
    std::array<sextant::ball_detector::Detection, 4> d;
    const auto r = det.detect({bgr.data, bgr.cols, bgr.rows, static_cast<int>(bgr.step[0]),
                               sextant::ball_detector::PixelOrder::kBgr},
                              d);
    ASSERT_EQ(r.status, sextant::ball_detector::DetectStatus::kOk);
    ASSERT_EQ(dets[i].utime, images[i].utime);
    ASSERT_EQ(dets[i].ndetections, r.count) << i;
    std::array<Eigen::Vector2d, 4> z;
    for (int k = 0; k < r.count; ++k) {
      EXPECT_EQ(dets[i].detections[k].u, static_cast<float>(d[k].u));
      EXPECT_EQ(dets[i].detections[k].v, static_cast<float>(d[k].v));
      EXPECT_EQ(dets[i].detections[k].area, static_cast<float>(d[k].area));
      z[k] = {d[k].u, d[k].v};
    }
    detected += r.count > 0;
    const auto s = trk.step(images[i].utime, std::span<const Eigen::Vector2d>(z.data(), r.count));
    const auto& t = tracks[i];
    EXPECT_EQ(t.utime, images[i].utime);
    EXPECT_EQ(t.units, "px");
    ASSERT_EQ(t.status == sextant::track_state_t::STATUS_NONE ||
                  t.status == sextant::track_state_t::STATUS_LOST,
              s.status == sextant::kalman::TrackStatus::kNone)
        << i;
    if (s.status == sextant::kalman::TrackStatus::kConfirmed) {
      ++confirmed;
      EXPECT_EQ(t.status, sextant::track_state_t::STATUS_CONFIRMED);
    }
    if (s.status == sextant::kalman::TrackStatus::kCoasting) {
      EXPECT_EQ(t.status, sextant::track_state_t::STATUS_COASTING);
    }
    EXPECT_EQ(t.reason, sextant::track_state_t::REASON_NONE);
    if (s.status == sextant::kalman::TrackStatus::kNone) continue;
    const auto& x = trk.filter().state();
    const auto& p = trk.filter().covariance();
    for (int a_ = 0; a_ < 4; ++a_) {
      EXPECT_NEAR(t.state[a_], x(a_), 1e-9) << i;
      for (int b_ = 0; b_ < 4; ++b_) EXPECT_NEAR(t.cov[4 * a_ + b_], p(a_, b_), 1e-9) << i;
    }
    // Look-ahead 0.1 s: the in-process core's extrapolation (the IMM's moment-matched prior).
    sextant::kalman::CvState xa;
    sextant::kalman::CvMatrix pa;
    trk.predict_ahead(0.1, xa, pa);
    EXPECT_NEAR(t.lookahead, 0.1, 0);
    EXPECT_NEAR(t.predicted[0], xa(0), 1e-9);
    EXPECT_NEAR(t.predicted[1], xa(1), 1e-9);
    EXPECT_NEAR(t.predicted_cov[0], pa(0, 0), 1e-6);
    EXPECT_NEAR(t.predicted_cov[3], pa(1, 1), 1e-6);
    if (!s.started && s.used_detection >= 0) {
      EXPECT_NEAR(t.nis, s.nis, 1e-9);
      nis_sum += s.nis;
      ++nis_n;
    }
  }
  EXPECT_GE(detected, 87) << "ball detected in fewer than 95% of the 91 frames";
  EXPECT_GE(confirmed, 80);
  // Final status: counters, NIS, and no allocation in steady state.
  const auto st = last_status(out);
  EXPECT_EQ(st.name, "tracker");
  EXPECT_EQ(st.steady_state_allocations, 0);
  EXPECT_EQ(st.last_error, "");
  EXPECT_EQ(detail_value(st.detail, "frames"), 91);
  EXPECT_EQ(detail_value(st.detail, "decoded"), 91);
  EXPECT_EQ(detail_value(st.detail, "frames_with_detection"), detected);
  EXPECT_EQ(detail_value(st.detail, "updates"), nis_n);
  const auto p = st.detail.find("nis_mean=");
  ASSERT_NE(p, std::string::npos);
  EXPECT_NEAR(std::strtod(st.detail.c_str() + p + 9, nullptr), nis_sum / nis_n, 1e-4);
  const auto rs = last_status(raw_out);
  EXPECT_EQ(rs.steady_state_allocations, 0);
  EXPECT_EQ(detail_value(rs.detail, "decoded"), 0);

  // The render tool draws the daemon's output log on the frames: one PNG per frame.
  if (!std::filesystem::exists(kRender)) GTEST_SKIP() << "missing " << kRender;
  const std::string render = kRender + " --log " + dir + "/out_a.lcm --frames " + kData +
                             "/frames --ball-csv " + kData + "/ball.csv --out " + dir +
                             "/overlay --scale 2 > " + dir + "/render.txt 2>&1";
  ASSERT_EQ(std::system(render.c_str()), 0) << read_text(dir + "/render.txt");
  int pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/overlay"))
    pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, 91);
  const std::string summary =
      "summary: " + std::to_string(detected) + " of 91 frames with a detection";
  EXPECT_NE(read_text(dir + "/render.txt").find(summary), std::string::npos)
      << read_text(dir + "/render.txt");
  const cv::Mat first = cv::imread(dir + "/overlay/001.png");
  EXPECT_EQ(first.cols, 320);
  EXPECT_EQ(first.rows, 240);
}

TEST(TrackerDaemon, BadInputIsDroppedAndCountedNeverFatal) {
  if (auto m = missing_inputs(); !m.empty()) GTEST_SKIP() << "missing " << m;
  const std::string dir = out_dir();
  const std::string model = train_model(dir);
  ASSERT_FALSE(model.empty());
  std::vector<std::filesystem::path> frames;
  for (const auto& e : std::filesystem::directory_iterator(kData + "/frames"))
    frames.push_back(e.path());
  std::sort(frames.begin(), frames.end());
  const std::string in = dir + "/bad_in.lcm";
  {
    lcm::LogFile log(in, "w");
    ASSERT_TRUE(log.good());
    std::int64_t t = 1'000'000;
    auto put = [&](const std::string& ch, const auto& msg) {
      std::vector<std::uint8_t> buf(static_cast<std::size_t>(msg.getEncodedSize()));
      (void)msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
      lcm::LogEvent e{};
      e.timestamp = t;
      e.channel = ch;
      e.datalen = static_cast<std::int32_t>(buf.size());
      e.data = buf.data();
      ASSERT_EQ(log.writeEvent(&e), 0);
    };
    for (int i = 0; i < 60; ++i) {
      const cv::Mat bgr =
          cv::imread(frames[static_cast<std::size_t>(i)].string(), cv::IMREAD_COLOR);
      sextant::image_t m{};
      m.utime = t;
      m.frame = "camera";
      m.width = bgr.cols;
      m.height = bgr.rows;
      m.row_stride = 3 * bgr.cols;
      m.encoding = i % 2 ? sextant::image_t::ENCODING_BGR8 : sextant::image_t::ENCODING_RGB8;
      cv::Mat px;
      if (i % 2)
        px = bgr;
      else
        cv::cvtColor(bgr, px, cv::COLOR_BGR2RGB);
      m.size = m.row_stride * m.height;
      m.data.assign(px.data, px.data + m.size);
      put("CAMERA", m);
      t += 33'000;
      if (i == 25) {
        sextant::image_t bad = m;
        bad.utime = t;
        bad.encoding = sextant::image_t::ENCODING_MONO8;
        put("CAMERA", bad);  // wrong encoding
        bad = m;
        bad.utime = t + 1;
        bad.size -= 3;
        bad.data.resize(static_cast<std::size_t>(bad.size));
        put("CAMERA", bad);  // size != stride * height
        bad = m;
        bad.utime = t + 2;
        bad.width = 200;
        bad.height = 96;
        bad.row_stride = 600;
        put("CAMERA",
            bad);  // wider than max_width (same byte count: decoding it needs no new memory)
        bad = m;
        bad.utime = t + 3;
        bad.encoding = sextant::image_t::ENCODING_PNG;
        bad.size = 100;
        bad.data.assign(100, 0x89);
        put("CAMERA", bad);  // not a PNG
        bad = m;
        bad.utime = m.utime - 1000;
        put("CAMERA", bad);  // time going backwards
        sextant::ball_detections_t d{};
        d.utime = t + 4;
        d.frame = "camera";
        d.image_width = 160;
        d.image_height = 120;
        d.ndetections = 1;
        d.detections.resize(1);
        d.detections[0].u = std::numeric_limits<float>::quiet_NaN();
        d.detections[0].v = 5;
        d.detections[0].radius = 1;
        d.detections[0].area = 3;
        d.detections[0].score = 0;
        put("EXT_DETECTIONS", d);  // NaN detection
        d.utime = t + 5;
        d.detections[0].u = static_cast<float>(m.width) / 2;
        put("EXT_DETECTIONS", d);  // a valid external detection (far from the ball: gated or new)
        // A truncated payload: the runtime's decode check.
        std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
        (void)m.encode(buf.data(), 0, static_cast<int>(buf.size()));
        lcm::LogEvent e{};
        e.timestamp = t;
        e.channel = "CAMERA";
        e.datalen = 1000;
        e.data = buf.data();
        ASSERT_EQ(log.writeEvent(&e), 0);
        t += 33'000;
      }
    }
  }
  ASSERT_EQ(run_tracker("--model " + model +
                            " --max_width 160 --max_height 120 --detections_in EXT_DETECTIONS"
                            " --replay_in " +
                            in + " --replay_out " + dir + "/bad_out.lcm",
                        dir + "/bad.txt"),
            0)
      << read_text(dir + "/bad.txt");
  const auto out = read_log(dir + "/bad_out.lcm");
  const auto st = last_status(out);
  SCOPED_TRACE(st.detail);
  EXPECT_EQ(detail_value(st.detail, "frames"), 65);  // 60 good + 5 bad that decoded
  EXPECT_EQ(detail_value(st.detail, "bad_encoding"), 1);
  EXPECT_EQ(detail_value(st.detail, "bad_size"), 1);
  EXPECT_EQ(detail_value(st.detail, "oversize"), 1);
  EXPECT_EQ(detail_value(st.detail, "decode_failed"), 1);
  EXPECT_EQ(detail_value(st.detail, "backwards"), 1);
  EXPECT_EQ(detail_value(st.detail, "bad_detections"), 1);
  EXPECT_EQ(detail_value(st.detail, "ext_messages"), 2);
  EXPECT_EQ(detail_value(st.detail, "frames_with_detection"), 60);
  const auto* cam = channel(st, "CAMERA");
  ASSERT_NE(cam, nullptr);
  EXPECT_EQ(cam->messages, 66);
  EXPECT_EQ(cam->dropped, 6);
  EXPECT_EQ(cam->decode_errors, 1);
  const auto* ext = channel(st, "EXT_DETECTIONS");
  ASSERT_NE(ext, nullptr);
  EXPECT_EQ(ext->dropped, 1);
  EXPECT_EQ(decode_all<sextant::track_state_t>(out, "BALL_TRACK").size(),
            61u);  // 60 frames + 1 external
  EXPECT_EQ(decode_all<sextant::ball_detections_t>(out, "BALL_DETECTIONS").size(), 60u);
  // Raw RGB8/BGR8 frames, bad messages and all: no heap allocation after warm-up.
  EXPECT_EQ(st.steady_state_allocations, 0);
  EXPECT_NE(st.last_error, "");
}

TEST(TrackerDaemon, ConfigurationErrorsNameTheFileAndField) {
  if (!std::filesystem::exists(kTracker)) GTEST_SKIP() << "missing " << kTracker;
  const std::string dir = out_dir();
  EXPECT_NE(run_tracker("--replay_in /dev/null", dir + "/e1.txt"), 0);
  EXPECT_NE(read_text(dir + "/e1.txt").find("model: required"), std::string::npos)
      << read_text(dir + "/e1.txt");
  EXPECT_NE(run_tracker("--model " + dir + "/absent.txt --replay_in /dev/null", dir + "/e2.txt"),
            0);
  EXPECT_NE(read_text(dir + "/e2.txt").find(dir + "/absent.txt"), std::string::npos)
      << read_text(dir + "/e2.txt");
  std::ofstream(dir + "/nan.txt") << "sextant_color_model 1\ncolor_space rgb\nthreshold nan\n";
  EXPECT_NE(run_tracker("--model " + dir + "/nan.txt --replay_in /dev/null", dir + "/e3.txt"), 0);
  EXPECT_NE(read_text(dir + "/e3.txt").find("nan.txt:3"), std::string::npos)
      << read_text(dir + "/e3.txt");
  EXPECT_NE(run_tracker("--detections_in BALL_DETECTIONS --camera_in '' --replay_in /dev/null",
                        dir + "/e4.txt"),
            0);
  EXPECT_NE(read_text(dir + "/e4.txt").find("detections_in"), std::string::npos)
      << read_text(dir + "/e4.txt");
  EXPECT_NE(run_tracker("--model x --measurement_sigma -1", dir + "/e5.txt"), 0);
  EXPECT_NE(read_text(dir + "/e5.txt").find("measurement_sigma"), std::string::npos)
      << read_text(dir + "/e5.txt");
}

TEST(TrackerDaemon, LiveFromTheLogPlayerInAPrivateNetworkNamespace) {
  if (auto m = missing_inputs(); !m.empty()) GTEST_SKIP() << "missing " << m;
  if (!std::filesystem::exists(kPlayer)) GTEST_SKIP() << "missing " << kPlayer;
  if (std::system("unshare -n true >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "unshare -n not permitted here";
  if (std::system("command -v lcm-logger >/dev/null") != 0) GTEST_SKIP() << "missing lcm-logger";
  const std::string dir = out_dir();
  const std::string model = train_model(dir);
  ASSERT_FALSE(model.empty());
  // Lockstep reference on the same frames.
  const std::string png_log = dir + "/t6.lcm";
  ASSERT_EQ(std::system(
                (kConvert + " " + kData + " " + png_log + " > " + dir + "/conv.txt 2>&1").c_str()),
            0);
  ASSERT_EQ(run_tracker("--model " + model + " --replay_in " + png_log + " --replay_out " + dir +
                            "/ref.lcm",
                        dir + "/ref.txt"),
            0);
  const std::string rec = dir + "/live.lcm", script = dir + "/live.sh", rc_file = dir + "/rc";
  sextant::testing::LiveNetnsRun run_spec;
  run_spec.lcm_url = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
  run_spec.recording = rec;
  run_spec.daemon = "'" + kTracker + "'" + kArgs + " --status_period 0.1 --model '" + model +
                    "' 2>'" + dir + "/tracker.txt'";
  run_spec.player = "'" + kPlayer + "' --quiet --no-keyboard --speed 2 '" + kData + "'";
  run_spec.rc_file = rc_file;
  std::ofstream(script) << sextant::testing::live_netns_script(run_spec);
  ASSERT_EQ(std::system(("unshare -n sh '" + script + "'").c_str()), 0)
      << read_text(dir + "/tracker.txt");
  EXPECT_EQ(read_text(rc_file), "0\n") << read_text(dir + "/tracker.txt");
  const auto live = read_log(rec);
  std::vector<const Event*> cam, live_tracks, ref_tracks;
  for (const auto& e : live) {
    if (e.channel == "CAMERA") cam.push_back(&e);
    if (e.channel == "BALL_TRACK") live_tracks.push_back(&e);
  }
  const auto ref = read_log(dir + "/ref.lcm");
  for (const auto& e : ref)
    if (e.channel == "BALL_TRACK") ref_tracks.push_back(&e);
  EXPECT_EQ(cam.size(), 91u);
  // Same frames in the same order through udpm: the same tracks as in lockstep, byte for byte.
  ASSERT_EQ(live_tracks.size(), ref_tracks.size());
  for (std::size_t i = 0; i < ref_tracks.size(); ++i)
    EXPECT_EQ(live_tracks[i]->data, ref_tracks[i]->data) << i;
  const auto statuses = decode_all<sextant::daemon_status_t>(live, "SEXTANT_STATUS");
  ASSERT_FALSE(statuses.empty());
  EXPECT_EQ(statuses.back().steady_state_allocations, 0);
  EXPECT_EQ(detail_value(statuses.back().detail, "frames"), 91);
}

namespace {
// A detections_in stream (no camera): the ball moves at 3 px/frame; `positions[k]` NaN = a frame
// with no detection. Events are written in the given order of (frame index) with utime 1 s + k/30.
void write_detections(const std::string& path, const std::vector<int>& order,
                      const std::vector<Eigen::Vector2d>& pos) {
  lcm::LogFile log(path, "w");
  ASSERT_TRUE(log.good());
  std::int64_t ts = 0;
  for (int k : order) {
    sextant::ball_detections_t m{};
    m.utime = 1'000'000 + 33'333 * static_cast<std::int64_t>(k);
    m.frame = "camera";
    m.image_width = 160;
    m.image_height = 120;
    const Eigen::Vector2d& p = pos[static_cast<std::size_t>(k)];
    if (std::isfinite(p(0))) {
      sextant::ball_detection_t d{};
      d.u = static_cast<float>(p(0));
      d.v = static_cast<float>(p(1));
      d.radius = 4;
      d.area = 50;
      d.score = 1;
      m.detections.push_back(d);
    }
    m.ndetections = static_cast<std::int32_t>(m.detections.size());
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
    (void)m.encode(buf.data(), 0, static_cast<int>(buf.size()));
    lcm::LogEvent e{};
    e.timestamp = ++ts;  // log order = arrival order
    e.channel = "DETS";
    e.datalen = static_cast<std::int32_t>(buf.size());
    e.data = buf.data();
    ASSERT_EQ(log.writeEvent(&e), 0);
  }
}
}  // namespace

TEST(TrackerDaemon, TrackLeavingTheImageIsPublishedLostOnceWithTheReason) {
  if (!std::filesystem::exists(kTracker)) GTEST_SKIP() << "missing " << kTracker;
  const std::string dir = out_dir();
  // 20 frames to the right at 3 px/frame from x = 28, 8 at 8 px/frame (to x = 151), then no
  // detections: frame 28 coasts (x ~ 159), frame 29 leaves the 160 px image (x ~ 167), before the
  // covariance limit. Frames 50-59: the ball reappears at (40, 60), a new track.
  std::vector<Eigen::Vector2d> pos(60, Eigen::Vector2d(NAN, NAN));
  for (int k = 0; k < 20; ++k) pos[static_cast<std::size_t>(k)] = {28.0 + 3.0 * k, 60.0};
  for (int k = 20; k < 28; ++k) pos[static_cast<std::size_t>(k)] = {87.0 + 8.0 * (k - 19), 60.0};
  for (int k = 50; k < 60; ++k) pos[static_cast<std::size_t>(k)] = {40.0, 60.0};
  std::vector<int> order(60);
  for (int k = 0; k < 60; ++k) order[static_cast<std::size_t>(k)] = k;
  write_detections(dir + "/in.lcm", order, pos);
  ASSERT_EQ(std::system((kTracker + " --camera_in '' --detections_in DETS --replay_in " + dir +
                         "/in.lcm --replay_out " + dir + "/out.lcm > " + dir + "/run.txt 2>&1")
                            .c_str()),
            0)
      << read_text(dir + "/run.txt");
  const auto tracks = decode_all<sextant::track_state_t>(read_log(dir + "/out.lcm"), "BALL_TRACK");
  ASSERT_EQ(tracks.size(), 60u);
  int lost = 0;
  for (std::size_t k = 0; k < tracks.size(); ++k) {
    const auto& t = tracks[k];
    if (t.status == sextant::track_state_t::STATUS_LOST) {
      ++lost;
      EXPECT_EQ(t.reason, sextant::track_state_t::REASON_LEFT_IMAGE);
      EXPECT_EQ(t.track_id, 1);
      EXPECT_GT(t.state[0], 160.0);  // the last coasted position, outside the image
      EXPECT_EQ(k, 29u);
    } else {
      EXPECT_EQ(t.reason, sextant::track_state_t::REASON_NONE) << k;
    }
    if (k >= 3 && k < 28) {
      EXPECT_EQ(t.status, sextant::track_state_t::STATUS_CONFIRMED) << k;
    }
    if (k == 28) {
      EXPECT_EQ(t.status, sextant::track_state_t::STATUS_COASTING);
    }
    if (k >= 50) {
      EXPECT_EQ(t.track_id, 2) << k;
    }
  }
  EXPECT_EQ(lost, 1);
  const auto st = last_status(read_log(dir + "/out.lcm"));
  EXPECT_EQ(detail_value(st.detail, "lost_left_image"), 1);
  EXPECT_EQ(detail_value(st.detail, "tracks_started"), 2);
}

TEST(TrackerDaemon, MissingDuplicatedOrOutOfOrderDetectionsKeepOneTrack) {
  if (!std::filesystem::exists(kTracker)) GTEST_SKIP() << "missing " << kTracker;
  const std::string dir = out_dir();
  std::vector<Eigen::Vector2d> pos(40);
  for (int k = 0; k < 40; ++k) pos[static_cast<std::size_t>(k)] = {20.0 + 3.0 * k, 30.0 + 1.0 * k};
  // Frame 10 missing, 15 twice, 20 after 21.
  std::vector<int> order;
  for (int k = 0; k < 40; ++k) {
    if (k == 10 || k == 20) continue;
    order.push_back(k);
    if (k == 15) order.push_back(15);
    if (k == 21) order.push_back(20);
  }
  write_detections(dir + "/in.lcm", order, pos);
  ASSERT_EQ(std::system((kTracker + " --camera_in '' --detections_in DETS --replay_in " + dir +
                         "/in.lcm --replay_out " + dir + "/out.lcm > " + dir + "/run.txt 2>&1")
                            .c_str()),
            0)
      << read_text(dir + "/run.txt");
  const auto out = read_log(dir + "/out.lcm");
  const auto tracks = decode_all<sextant::track_state_t>(out, "BALL_TRACK");
  ASSERT_EQ(tracks.size(), 38u);  // the repeat and the late frame are dropped
  for (const auto& t : tracks) {
    EXPECT_EQ(t.track_id, 1);
    EXPECT_NE(t.status, sextant::track_state_t::STATUS_LOST);
  }
  EXPECT_EQ(tracks.back().status, sextant::track_state_t::STATUS_CONFIRMED);
  EXPECT_NEAR(tracks.back().state[0], 20.0 + 3.0 * 39, 0.5);
  const auto st = last_status(out);
  EXPECT_EQ(detail_value(st.detail, "backwards"), 2);
  EXPECT_EQ(detail_value(st.detail, "tracks_started"), 1);
}
