// Colour model file: round trip, and malformed files rejected with an error naming file, line and
// field; FIFOs, devices and oversize files refused without reading. Regions file parsing. Plane
// fits (affine / homography) against known maps.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "plane_fit.hpp"
#include "sextant/color_training/labelled_pixels.hpp"
#include "sextant/io/color_model_file.hpp"

namespace ct = sextant::color_training;
namespace sb = sextant::ball_detector;

namespace {

std::string out_dir() {
  const std::string d = SEXTANT_TEST_OUTPUT_DIR;
  std::filesystem::create_directories(d);
  return d;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string p = out_dir() + "/" + name;
  std::ofstream(p) << text;
  return p;
}

sb::ColorModel sample_model() {
  sb::ColorModel m;
  m.space = sb::ColorSpace::kYCrCb;
  m.threshold = 1.25;
  std::array<double, 2> w{0.25, 0.75};
  std::array<Eigen::Vector3d, 2> mu{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(100, 120, 90.5)};
  std::array<Eigen::Matrix3d, 2> cov;
  cov[0] << 4, 1, 0.5, 1, 3, 0.2, 0.5, 0.2, 2;
  cov[1] = Eigen::Matrix3d::Identity() * 7.0;
  EXPECT_TRUE(m.mixture.set(2, w, mu, cov));
  std::array<double, 1> wb{1.0};
  std::array<Eigen::Vector3d, 1> mb{Eigen::Vector3d(50, 60, 70)};
  std::array<Eigen::Matrix3d, 1> cb{Eigen::Matrix3d::Identity() * 30.0};
  EXPECT_TRUE(m.background.set(1, wb, mb, cb));
  m.has_background = true;
  return m;
}

TEST(TrackerColorModelFile, RoundTripIsExact) {
  const sb::ColorModel m = sample_model();
  const std::string p = out_dir() + "/model.txt";
  ASSERT_EQ(sextant::io::write_color_model(p, m), "");
  sb::ColorModel r;
  ASSERT_EQ(sextant::io::read_color_model(p, r), "");
  EXPECT_EQ(r.space, m.space);
  EXPECT_EQ(r.threshold, m.threshold);
  ASSERT_TRUE(r.has_background);
  ASSERT_EQ(r.mixture.components(), 2);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(r.mixture.weight(k), m.mixture.weight(k));
    EXPECT_EQ(r.mixture.component(k).mean(), m.mixture.component(k).mean());
    EXPECT_EQ(r.mixture.component(k).covariance(), m.mixture.component(k).covariance());
  }
  EXPECT_EQ(r.log_likelihood_rgb(10, 200, 30), m.log_likelihood_rgb(10, 200, 30));
}

const char* kGood =
    "sextant_color_model 1\ncolor_space rgb\nthreshold -12\nball_components 1\n"
    "component 1 10 20 30 4 0 0 4 0 4\nbackground_components 0\n";

std::string error_of(const std::string& name, std::string text) {
  sb::ColorModel m;
  return sextant::io::read_color_model(write(name, text), m);
}

TEST(TrackerColorModelFile, MalformedModelsGiveClearErrors) {
  EXPECT_EQ(error_of("good.txt", kGood), "");
  auto has = [](const std::string& e, const std::string& what) {
    return e.find(what) != std::string::npos
               ? ::testing::AssertionSuccess()
               : ::testing::AssertionFailure() << "error '" << e << "' lacks '" << what << "'";
  };
  std::string t = kGood;
  EXPECT_TRUE(has(error_of("nan.txt", std::string(kGood).replace(t.find("10 20"), 2, "nan")),
                  "mean[0] is not finite"));
  EXPECT_TRUE(has(error_of("nan.txt", std::string(kGood).replace(t.find("10 20"), 2, "nan")),
                  "nan.txt:5:"));
  EXPECT_TRUE(has(error_of("short.txt", std::string(kGood).replace(t.find(" 4\nback"), 2, "")),
                  "expected 10 numbers"));
  EXPECT_TRUE(has(error_of("space.txt", std::string(kGood).replace(t.find("rgb"), 3, "lab")),
                  "color_space: unknown 'lab'"));
  EXPECT_TRUE(has(error_of("k.txt", std::string(kGood).replace(t.find("ball_components 1"), 17,
                                                               "ball_components 2")),
                  "expected 'component' line 1"));
  EXPECT_TRUE(has(
      error_of("w.txt", std::string(kGood).replace(t.find("component 1 "), 12, "component 0.5 ")),
      "weights sum to 0.5"));
  EXPECT_TRUE(
      has(error_of("spd.txt", std::string(kGood).replace(t.find("4 0 0 4 0 4"), 11, "4 9 0 4 0 4")),
          "not positive definite"));
  EXPECT_TRUE(has(error_of("magic.txt", "hello 1\n"), "not a colour model"));
  EXPECT_TRUE(has(error_of("empty.txt", "# nothing\n"), "empty file"));
  EXPECT_TRUE(has(error_of("trail.txt", std::string(kGood) + "extra 1\n"), "unexpected content"));
  sb::ColorModel m;
  EXPECT_TRUE(has(sextant::io::read_color_model(out_dir() + "/absent.txt", m), "cannot open"));
}

// A model path naming a FIFO nobody writes, /dev/zero or an oversize file: refused at once with
// the path named (open() would block on the FIFO, getline read /dev/zero without end). Run in
// a child with a deadline so that a reader that blocks fails the test instead of hanging it.
TEST(TrackerColorModelFile, NonRegularOrOversizeFilesAreRefusedWithoutReading) {
  const std::string fifo = out_dir() + "/model_fifo.txt";
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string big = write("model_big.txt", std::string(2 << 20, '#'));
  for (const std::string& path : {fifo, std::string("/dev/zero"), big}) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(fds[0]);
      sb::ColorModel m;
      const std::string e = sextant::io::read_color_model(path, m);
      (void)!::write(fds[1], e.data(), e.size());
      ::_exit(0);
    }
    ::close(fds[1]);
    const auto start = std::chrono::steady_clock::now();
    int status = 0;
    bool hung = false;
    while (::waitpid(pid, &status, WNOHANG) != pid) {
      if (std::chrono::steady_clock::now() - start > std::chrono::seconds(20)) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        hung = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::string err;
    char buf[512];
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;)
      err.append(buf, static_cast<std::size_t>(n));
    ::close(fds[0]);
    EXPECT_FALSE(hung) << path;
    EXPECT_EQ(err.rfind(path + ": ", 0), 0u) << err;
    EXPECT_NE(err.find(path == big ? "exceeds the limit" : "not a regular file"), std::string::npos)
        << err;
  }
  std::filesystem::remove(fifo);
}

TEST(TrackerColorModelFile, PixelCsvAndRegionsParsing) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> px;
  EXPECT_EQ(sextant::io::read_pixel_csv(write("px.csv", "r,g,b\n1,2,3\n4,5,6\n"), px), "");
  EXPECT_EQ(px.cols(), 2);
  EXPECT_EQ(px(2, 1), 6);
  EXPECT_NE(sextant::io::read_pixel_csv(write("px2.csv", "r,g,b\n1,2,300\n"), px)
                .find("px2.csv:2: field 3"),
            std::string::npos);
  EXPECT_NE(sextant::io::read_pixel_csv(write("px3.csv", "r,g,b\n"), px).find("no pixels"),
            std::string::npos);
  std::vector<ct::RegionLabel> labels;
  EXPECT_EQ(ct::read_regions(
                write("reg.csv", "# c\nimg.png,circle,10,20,3\n/abs.png,rect,1,2,3,4\n"), labels),
            "");
  ASSERT_EQ(labels.size(), 2u);
  EXPECT_EQ(labels[0].image, out_dir() + "/img.png");
  EXPECT_FALSE(labels[1].circle);
  EXPECT_EQ(labels[1].d, 4);
  labels.clear();
  EXPECT_NE(
      ct::read_regions(write("reg2.csv", "img.png,oval,1,2,3\n"), labels).find("reg2.csv:1: shape"),
      std::string::npos);
  EXPECT_NE(
      ct::read_regions(write("reg3.csv", "img.png,circle,1,2\n"), labels).find("circle needs"),
      std::string::npos);
  // a missing image is reported by name
  labels.clear();
  ASSERT_EQ(ct::read_regions(write("reg4.csv", "missing.png,circle,1,2,3\n"), labels), "");
  std::vector<double> pos, neg;
  EXPECT_NE(
      ct::collect_region_pixels(labels, 2, 1, pos, neg).find("missing.png: cannot read image"),
      std::string::npos);
}

TEST(TrackerPlaneFit, RecoversKnownAffineAndHomography) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 160);
  Eigen::Matrix3d h;
  h << 0.01, 0.002, -0.5, -0.001, 0.012, 0.3, 0.0004, 0.0006, 1.0;
  std::vector<Eigen::Vector2d> uv, xy, xy_aff;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector2d p(u(rng), u(rng) * 0.75);
    const Eigen::Vector3d q = h * Eigen::Vector3d(p(0), p(1), 1);
    uv.push_back(p);
    xy.push_back(q.head<2>() / q(2));
    xy_aff.emplace_back(0.01 * p(0) - 0.002 * p(1) + 1, 0.003 * p(0) + 0.02 * p(1) - 2);
  }
  const auto fh = sextant::track_render::fit_homography(uv, xy);
  ASSERT_TRUE(fh.ok);
  EXPECT_LT(fh.rms, 1e-9);
  EXPECT_LT((fh.h - h).norm(), 1e-8);
  const auto fa = sextant::track_render::fit_affine(uv, xy_aff);
  ASSERT_TRUE(fa.ok);
  EXPECT_LT(fa.rms, 1e-12);
  EXPECT_GT(sextant::track_render::fit_affine(uv, xy).rms, 1e-3);  // a projective map is not affine
}

}  // namespace
