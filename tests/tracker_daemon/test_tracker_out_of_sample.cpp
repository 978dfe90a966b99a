// The tracker daemon's detector and tracker configuration (TrackerConfig, the shipped defaults)
// scored on the three course image sets against a ball reference independent of the colour model
// (tests/tracker_daemon/reference/w2_*_ball.csv: red-excess blobs checked by eye). The colour
// model is trained on training6's labelled circles, the quiet-mode noise on training6: training6
// is in-sample, testing out-of-sample; training5 is out-of-sample for the colour model, while the
// manoeuvre noise, the recall and max_position_sigma were sized on it (README.md). Prints one line
// of figures per set (daemons/tracker/README.md quotes them) and a per-frame table under the test
// output dir.
//
// Bars (training5): one track from the first frame with the ball to the last, track error <= 5 px
// on every frame where the ball is visible; the ball found in every frame where it is visible but
// the palest (at most one miss); no detection away from the ball. training6 and testing: one
// track, every visible frame detected, track error <= 5 px.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sextant/ball_detector/ball_detector.hpp"
#include "sextant/io/color_model_file.hpp"
#include "sextant/kalman/ball_tracker.hpp"
#include "sextant/tracker/tracker_config.hpp"

namespace sb = sextant::ball_detector;
namespace sk = sextant::kalman;
namespace fs = std::filesystem;

namespace {

const std::string kW2 = std::string(SEXTANT_SHARED_DATA_DIR) + "/course/w2/";
const std::string kTrain =
    std::string(SEXTANT_BINARY_DIR) + "/tools/color_training/sextant-train-color";
const std::string kRegions =
    std::string(SEXTANT_SOURCE_DIR) + "/tools/color_training/labels/w2_training6_regions.csv";

struct Ref {
  double x = NAN, y = NAN, r = 0;
  [[nodiscard]] bool visible() const { return std::isfinite(x); }
};

std::vector<Ref> read_reference(const std::string& set) {
  std::ifstream in(std::string(SEXTANT_SOURCE_DIR) + "/tests/tracker_daemon/reference/w2_" + set +
                   "_ball.csv");
  std::vector<Ref> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'f') continue;
    Ref r;
    int k = 0;
    double area = 0;
    char c;
    std::istringstream s(line);
    std::string xs, ys;
    s >> k >> c;
    std::getline(s, xs, ',');
    std::getline(s, ys, ',');
    s >> r.r >> c >> area;
    r.x = std::strtod(xs.c_str(), nullptr);
    r.y = std::strtod(ys.c_str(), nullptr);
    EXPECT_EQ(k, static_cast<int>(out.size()) + 1) << set;
    out.push_back(r);
  }
  return out;
}

// Frame times: the image folder's csv rows (training5's 23 rows extended at their median
// interval, as datasets/image_folder.hpp does; only the spacing matters to the tracker here).
std::vector<std::int64_t> frame_times(const std::string& set, std::size_t frames) {
  std::ifstream in(kW2 + set + (set == "testing" ? "/times.csv" : "/ball.csv"));
  std::string line;
  std::getline(in, line);
  std::vector<std::int64_t> t;
  while (std::getline(in, line))
    t.push_back(std::llround(std::stod(line.substr(0, line.find(','))) * 1e6));
  std::vector<std::int64_t> d;
  for (std::size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  std::sort(d.begin(), d.end());
  while (t.size() < frames) t.push_back(t.back() + d[d.size() / 2]);
  return t;
}

struct Score {
  int frames = 0, visible = 0, detected = 0, false_detections = 0;
  double det_err_mean = 0, det_err_max = 0;
  int tracks_started = 0, track_breaks = 0, first_sight = -1, confirmed_at = -1, last_tracked = -1;
  int visible_untracked = 0, coasting = 0, reacquired = 0;
  double track_err_mean = 0, track_err_max = 0;
  std::string table;
};

// Frames [blank_from, blank_to) (0-based) get no detections: a simulated occlusion.
Score run(const std::string& set, const sb::ColorModel& model,
          const sextant::tracker::TrackerConfig& cfg, int blank_from = 0, int blank_to = 0) {
  Score s;
  std::vector<fs::path> frames;
  for (const auto& e : fs::directory_iterator(kW2 + set + "/frames")) frames.push_back(e.path());
  std::sort(frames.begin(), frames.end());
  const auto ref = read_reference(set);
  EXPECT_EQ(ref.size(), frames.size()) << set;
  const auto times = frame_times(set, frames.size());
  sb::BallDetector det(cfg.detector, model);
  sk::BallTracker trk(cfg.tracker);
  s.frames = static_cast<int>(frames.size());
  int det_n = 0, trk_n = 0;
  char row[256];
  for (std::size_t i = 0; i < frames.size() && i < ref.size(); ++i) {
    const cv::Mat bgr = cv::imread(frames[i].string(), cv::IMREAD_COLOR);
    std::array<sb::Detection, 4> d;
    const auto r = det.detect(
        {bgr.data, bgr.cols, bgr.rows, static_cast<int>(bgr.step[0]), sb::PixelOrder::kBgr}, d);
    std::array<Eigen::Vector2d, 4> z;
    for (int k = 0; k < r.count; ++k) z[k] = {d[k].u, d[k].v};
    const int count =
        (static_cast<int>(i) >= blank_from && static_cast<int>(i) < blank_to) ? 0 : r.count;
    const Ref& g = ref[i];
    double err = NAN;
    for (int k = 0; k < r.count; ++k) {
      const double e = std::hypot(d[k].u - g.x, d[k].v - g.y);
      if (!g.visible() || e > g.r + 3.0) {
        ++s.false_detections;
      } else if (!(err <= e)) {
        err = e;
      }
    }
    if (g.visible()) {
      ++s.visible;
      if (s.first_sight < 0) s.first_sight = static_cast<int>(i);
      if (std::isfinite(err)) {
        ++s.detected;
        s.det_err_mean += err;
        s.det_err_max = std::max(s.det_err_max, err);
        ++det_n;
      }
    }
    trk.set_region({0, 0}, {double(bgr.cols), double(bgr.rows)});
    const auto st = trk.step(times[i], std::span<const Eigen::Vector2d>(z.data(), count));
    s.tracks_started += st.started;
    s.reacquired += st.reacquired;
    if (st.lost && g.visible()) ++s.track_breaks;
    const bool tracked =
        st.status == sk::TrackStatus::kConfirmed || st.status == sk::TrackStatus::kCoasting;
    s.coasting += st.status == sk::TrackStatus::kCoasting;
    if (tracked && s.confirmed_at < 0) s.confirmed_at = static_cast<int>(i);
    double terr = NAN;
    if (st.status != sk::TrackStatus::kNone && g.visible()) {
      terr = std::hypot(trk.filter().state()(0) - g.x, trk.filter().state()(1) - g.y);
      s.track_err_mean += terr;
      s.track_err_max = std::max(s.track_err_max, terr);
      ++trk_n;
      s.last_tracked = static_cast<int>(i);
    } else if (g.visible()) {
      ++s.visible_untracked;
    }
    std::snprintf(
        row, sizeof row,
        "%3zu ref %6.2f %6.2f det %d err %5.2f status %d%s%s mu_m %.3f x %7.2f %7.2f terr %6.2f\n",
        i + 1, g.x, g.y, r.count, err, static_cast<int>(st.status), st.started ? " started" : "",
        st.lost ? (std::string(" lost:") + sk::loss_reason_name(st.loss_reason)).c_str() : "",
        trk.manoeuvre_probability(), trk.filter().state()(0), trk.filter().state()(1), terr);
    s.table += row;
  }
  if (det_n > 0) s.det_err_mean /= det_n;
  if (trk_n > 0) s.track_err_mean /= trk_n;
  return s;
}

std::string train_model(const std::string& dir, const std::string& space = "rgb",
                        const std::string& recall = "0.999") {
  const std::string model = dir + "/model_" + space + "_" + recall + ".txt";
  const std::string cmd = kTrain + " --regions " + kRegions + " --data-dir " +
                          SEXTANT_SHARED_DATA_DIR + " --recall " + recall + " --color-space " +
                          space + " --out " + model + " > " + dir + "/train_" + space + "_" +
                          recall + ".txt 2>&1";
  return std::system(cmd.c_str()) == 0 ? model : "";
}

class TrackerOutOfSample : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::string(SEXTANT_TEST_OUTPUT_DIR) + "/out_of_sample";
    fs::create_directories(dir_);
    if (!fs::exists(kW2 + "training5/frames")) return;  // each test skips naming the folder
    const std::string m = train_model(dir_);
    train_error_ = m.empty() ? "sextant-train-color failed (see " + dir_ + "/train_*.txt)"
                             : sextant::io::read_color_model(m, model_);
    have_model_ = train_error_.empty();
  }
  Score score(const std::string& set, const char* tuned) {
    sextant::tracker::TrackerConfig cfg;
    Score s = run(set, model_, cfg);
    std::ofstream(dir_ + "/" + set + "_frames.txt") << s.table;
    std::printf(
        "%s (%s): detected %d/%d visible frames (%d frames), false %d, detection error mean %.2f "
        "max %.2f px; "
        "tracks %d, breaks %d, confirmed at frame %d (ball from %d), tracked to frame %d, visible "
        "untracked %d, "
        "coasting %d, re-acquired %d, track error mean %.2f max %.2f px\n",
        set.c_str(), tuned, s.detected, s.visible, s.frames, s.false_detections, s.det_err_mean,
        s.det_err_max, s.tracks_started, s.track_breaks, s.confirmed_at + 1, s.first_sight + 1,
        s.last_tracked + 1, s.visible_untracked, s.coasting, s.reacquired, s.track_err_mean,
        s.track_err_max);
    return s;
  }
  static inline std::string dir_;
  static inline sb::ColorModel model_;
  static inline bool have_model_ = false;
  static inline std::string train_error_;
};

TEST_F(TrackerOutOfSample, Training5OneTrackFromFirstSightToTheEnd) {
  if (!fs::exists(kW2 + "training5/frames"))
    GTEST_SKIP() << "missing " << kW2 << "training5/frames";
  ASSERT_TRUE(have_model_) << train_error_;
  const Score s = score("training5", "colour model out-of-sample");
  EXPECT_EQ(s.visible, 53);  // frames 4-56 (frames 1-3: no ball)
  EXPECT_GE(s.detected, s.visible - 1);
  EXPECT_EQ(s.false_detections, 0);
  EXPECT_LE(s.det_err_max, 2.0);
  EXPECT_EQ(s.tracks_started, 1);
  EXPECT_EQ(s.track_breaks, 0);
  EXPECT_EQ(s.last_tracked, s.frames - 1);
  EXPECT_EQ(s.visible_untracked, 0);
  EXPECT_LE(s.track_err_max, 5.0);
}

TEST_F(TrackerOutOfSample, Training5ReacquiresAfterAnOcclusion) {
  // Detections removed for n consecutive frames from frame 30 (1-based 31; the ball rolls at
  // ~0.5 px/frame there): the coasting track takes the ball again on the next frame up to the
  // longest gap the covariance limit allows; longer gaps end it (LOST, covariance) and a new
  // track starts.
  if (!fs::exists(kW2 + "training5/frames"))
    GTEST_SKIP() << "missing " << kW2 << "training5/frames";
  ASSERT_TRUE(have_model_) << train_error_;
  int longest = 0;
  for (int n = 1; n <= 8; ++n) {
    const Score s = run("training5", model_, sextant::tracker::TrackerConfig(), 30, 30 + n);
    std::printf(
        "training5, %d frames without detections from frame 31: tracks %d, re-acquired %d, "
        "coasting %d, "
        "track error max %.2f px\n",
        n, s.tracks_started, s.reacquired, s.coasting, s.track_err_max);
    if (s.tracks_started == 1 && s.reacquired == 1 && s.coasting == n) {
      EXPECT_EQ(longest, n - 1) << "re-acquired after a longer gap but not after a shorter one";
      longest = n;
      EXPECT_LE(s.track_err_max, 5.0);
    } else {
      EXPECT_EQ(s.tracks_started, 2) << n;  // lost once, then a new track
    }
  }
  std::printf("training5: longest occlusion re-acquired by the same track: %d frames\n", longest);
  EXPECT_EQ(longest, 4);
}

TEST_F(TrackerOutOfSample, Training6InSample) {
  if (!fs::exists(kW2 + "training5/frames"))
    GTEST_SKIP() << "missing " << kW2 << "training5/frames";
  ASSERT_TRUE(have_model_) << train_error_;
  const Score s = score("training6", "in-sample");
  EXPECT_EQ(s.detected, s.visible);
  EXPECT_EQ(s.false_detections, 0);
  EXPECT_EQ(s.tracks_started, 1);
  EXPECT_EQ(s.track_breaks, 0);
  EXPECT_LE(s.track_err_max, 5.0);
}

TEST_F(TrackerOutOfSample, TestingOutOfSample) {
  if (!fs::exists(kW2 + "training5/frames"))
    GTEST_SKIP() << "missing " << kW2 << "training5/frames";
  ASSERT_TRUE(have_model_) << train_error_;
  const Score s = score("testing", "out-of-sample");
  EXPECT_EQ(s.detected, s.visible);
  EXPECT_EQ(s.false_detections, 0);
  EXPECT_EQ(s.tracks_started, 1);
  EXPECT_EQ(s.track_breaks, 0);
  EXPECT_LE(s.track_err_max, 5.0);
}

TEST_F(TrackerOutOfSample, ColourModelVariantsUnderChangingLight) {
  // training5 frames 54-56: a small, paler ball. Colour space and recall (the threshold) of the
  // training6 model, each scored with the daemon's detector defaults on the three sets and on w1
  // (where every blob of a red-ball model must lie on one of the red balls of frames 11-18: the
  // blobs of the recall-0.99 RGB model, checked by eye). RGB and YCrCb at recall 0.999 find the
  // ball in every visible frame; every variant at 0.99, and HSV at 0.999, miss some.
  if (!fs::exists(kW2 + "training5/frames"))
    GTEST_SKIP() << "missing " << kW2 << "training5/frames";
  ASSERT_TRUE(have_model_) << train_error_;
  const std::string w1 = std::string(SEXTANT_SHARED_DATA_DIR) + "/course/w1/train";
  auto w1_blobs = [&](const sb::ColorModel& m) {
    sextant::tracker::TrackerConfig cfg;
    sb::BallDetector det(cfg.detector, m);
    std::vector<std::pair<int, Eigen::Vector2d>> out;
    for (int i = 1; i <= 19; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "/%03d.png", i);
      const cv::Mat bgr = cv::imread(w1 + name, cv::IMREAD_COLOR);
      std::array<sb::Detection, 4> d;
      const auto r = det.detect(
          {bgr.data, bgr.cols, bgr.rows, static_cast<int>(bgr.step[0]), sb::PixelOrder::kBgr}, d);
      for (int k = 0; k < r.count; ++k) out.push_back({i, {d[k].u, d[k].v}});
    }
    return out;
  };
  std::vector<std::pair<int, Eigen::Vector2d>> w1_ref;
  for (const char* recall : {"0.99", "0.999"}) {
    for (const char* space : {"rgb", "ycrcb", "hsv"}) {
      sb::ColorModel m;
      ASSERT_EQ(sextant::io::read_color_model(train_model(dir_, space, recall), m), "") << space;
      sextant::tracker::TrackerConfig cfg;
      const Score s5 = run("training5", m, cfg), s6 = run("training6", m, cfg),
                  st = run("testing", m, cfg);
      const auto b = w1_blobs(m);
      if (w1_ref.empty()) w1_ref = b;
      bool same_w1 = b.size() == w1_ref.size();
      for (std::size_t k = 0; same_w1 && k < b.size(); ++k)
        same_w1 = b[k].first == w1_ref[k].first && (b[k].second - w1_ref[k].second).norm() < 2.0;
      std::printf(
          "%s recall %s: training5 %d/%d, training6 %d/%d, testing %d/%d, false %d; w1 %zu "
          "blobs%s\n",
          space, recall, s5.detected, s5.visible, s6.detected, s6.visible, st.detected, st.visible,
          s5.false_detections + s6.false_detections + st.false_detections, b.size(),
          same_w1 ? " (the same as rgb 0.99)" : "");
      EXPECT_EQ(s5.false_detections + s6.false_detections + st.false_detections, 0)
          << space << recall;
      EXPECT_EQ(st.detected, 81);
      EXPECT_TRUE(same_w1) << space << recall;
      const bool used = std::string(recall) == "0.999" && std::string(space) != "hsv";
      if (used) {  // the threshold recovers the pale frames and training6's smallest balls
        EXPECT_EQ(s5.detected, 53) << space;
        EXPECT_EQ(s6.detected, 91) << space;
      } else {
        EXPECT_LT(s5.detected, 53) << space << recall;
      }
    }
  }
  for (const auto& [frame, p] : w1_ref) {
    EXPECT_GE(frame, 11);
    EXPECT_LE(frame, 18);
  }
}

TEST(TrackerDefaultMinArea, W1SpecksDroppedBallsKept) {
  // w1 (yellow ball, a different camera set-up; balls of 250-640 px) with the course's labelled
  // pixels against its frames, as tools/color_training/README.md trains it. Every frame's largest
  // blob is the ball (the ball masks of tests/tracker_detector). At the daemon's min_area the
  // 6-16 px specks on frame edges and the robot are gone; what remains beside the ball are the
  // second balls cut by the bottom edge (006: 51 px, 010: 41 px) and two robot blobs (017: 62 and
  // 47 px), checked by eye; at min_area 4 eight frames have extra blobs.
  const std::string w1 = std::string(SEXTANT_SHARED_DATA_DIR) + "/course/w1";
  if (!fs::exists(w1 + "/ball_pixels_rgb.csv") || !fs::exists(kTrain))
    GTEST_SKIP() << "missing w1 or the tool";
  const std::string dir = std::string(SEXTANT_TEST_OUTPUT_DIR) + "/w1";
  fs::create_directories(dir);
  const std::string cmd = kTrain + " --pixels " + w1 + "/ball_pixels_rgb.csv --background-frames " +
                          w1 + "/train --color-space rgb --out " + dir + "/model.txt > " + dir +
                          "/train.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  sb::ColorModel model;
  ASSERT_EQ(sextant::io::read_color_model(dir + "/model.txt", model), "");
  for (int min_area : {sextant::tracker::TrackerConfig().detector.min_area, 4}) {
    sextant::tracker::TrackerConfig cfg;
    cfg.detector.min_area = min_area;
    sb::BallDetector det(cfg.detector, model);
    std::vector<int> extra;
    for (int i = 1; i <= 19; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "/train/%03d.png", i);
      const cv::Mat bgr = cv::imread(w1 + name, cv::IMREAD_COLOR);
      ASSERT_FALSE(bgr.empty()) << name;
      std::array<sb::Detection, 4> d;
      const auto r = det.detect(
          {bgr.data, bgr.cols, bgr.rows, static_cast<int>(bgr.step[0]), sb::PixelOrder::kBgr}, d);
      ASSERT_GE(r.count, 1) << name;
      EXPECT_GT(d[0].area, 200) << name;  // the ball first
      if (r.count > 1) extra.push_back(i);
    }
    if (min_area == 4) {
      EXPECT_EQ(extra.size(), 8u);
    } else {
      EXPECT_EQ(extra, (std::vector<int>{6, 10, 17}));
    }
  }
}

}  // namespace
