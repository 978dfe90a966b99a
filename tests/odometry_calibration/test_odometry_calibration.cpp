// Wheel calibration: exact synthetic motions give the parameters back (the reference is an
// independent fine-step integration); the simulator's wheel parameters are recovered within
// 1 % by the executable, with errors inside the reported uncertainties; the BreezySLAM reader
// names bad lines and reads the real logs.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "sextant/odometry_calibration/breezyslam_log.hpp"
#include "sextant/odometry_calibration/wheel_calibration.hpp"

namespace oc = sextant::odometry_calibration;
namespace fs = std::filesystem;

namespace {

std::string out_path(const std::string& name) {
  fs::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  return std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" + name;
}

std::string read_text(const std::string& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int run(const std::string& cmd) {
  const int s = std::system(cmd.c_str());
  return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
}

// "key = value  # +- sigma m" from the tool's output (a line starting with key).
bool parse_line(const std::string& text, const std::string& key, double& value, double& sigma) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) != 0 || line.size() <= key.size() + 3) continue;
    value = std::stod(line.substr(key.size() + 3));
    const auto pm = line.find("+- ");
    sigma = pm == std::string::npos ? NAN : std::stod(line.substr(pm + 3));
    return true;
  }
  return false;
}

}  // namespace

// Random piecewise-constant wheel speeds with known parameters; the reference pose is
// integrated with 1000 Euler sub-steps per sample (independent of the calibration's model).
TEST(OdometryCalibration, ExactSyntheticMotionGivesTheParametersBack) {
  const double n_rev = 4096, r_l = 0.0731, r_r = 0.0752, b = 0.412;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> speed(-0.2, 0.8);
  std::vector<oc::CalibrationSample> samples(1);
  double cl = 0, cr = 0;
  Eigen::Vector3d pose(1.0, -2.0, 0.3);
  samples[0].reference = pose;
  for (int k = 1; k <= 3000; ++k) {
    const double vl = speed(rng), vr = speed(rng), dt = 0.05;
    constexpr int kSub = 1000;
    for (int i = 0; i < kSub; ++i) {
      const double ds = 0.5 * (vl + vr) * dt / kSub, dth = (vr - vl) / b * dt / kSub;
      pose.x() += ds * std::cos(pose.z() + 0.5 * dth);
      pose.y() += ds * std::sin(pose.z() + 0.5 * dth);
      pose.z() += dth;
    }
    cl += vl * dt / (2 * std::numbers::pi * r_l) * n_rev;
    cr += vr * dt / (2 * std::numbers::pi * r_r) * n_rev;
    oc::CalibrationSample s;
    s.utime = 50'000LL * k;
    s.left = cl;
    s.right = cr;
    s.reference = {pose.x(), pose.y(), std::remainder(pose.z(), 2 * std::numbers::pi)};
    samples.push_back(s);
  }
  oc::CalibrationOptions opt;
  opt.ticks_per_revolution = n_rev;
  oc::CalibrationResult r;
  ASSERT_EQ(oc::calibrate(samples, opt, r), "");
  EXPECT_NEAR(r.left_wheel_radius / r_l, 1.0, 1e-5);
  EXPECT_NEAR(r.right_wheel_radius / r_r, 1.0, 1e-5);
  EXPECT_NEAR(r.track_width / b, 1.0, 1e-5);
  EXPECT_LT(r.heading_rms, 1e-6);
  EXPECT_GT(r.segments, 50);
  // The wrong resolution scales the radii: the fit follows the data.
  opt.ticks_per_revolution = 2 * n_rev;
  ASSERT_EQ(oc::calibrate(samples, opt, r), "");
  EXPECT_NEAR(r.left_wheel_radius / (2 * r_l), 1.0, 1e-5);

  // Degenerate and bad inputs are named.
  std::vector<oc::CalibrationSample> still(samples.begin(), samples.begin() + 2);
  EXPECT_NE(oc::calibrate(still, opt, r), "");
  auto bad = samples;
  bad[5].left = NAN;
  EXPECT_EQ(oc::calibrate(bad, opt, r).rfind("sample 5", 0), 0u);
}

// The simulator with unequal wheels (0.5 % and 1.2 % off the nominal 77 mm, a 4.5 % wider
// track), slip noise on, one lap: recovered within 1 % through the executable.
TEST(OdometryCalibration, RecoversTheSimulatorsWheelParameters) {
  const std::string log = out_path("sim.lcm"), out = out_path("calib.txt");
  ASSERT_EQ(run(std::string(SEXTANT_SIM_EXE) + " --out " + log +
                " --wheel-ticks --left-wheel-radius 0.0766 --right-wheel-radius 0.0779"
                " --track-width 0.345 --beams 8 --quiet > " +
                out + " 2>&1"),
            0)
      << read_text(out);
  ASSERT_EQ(run(std::string(SEXTANT_CALIBRATE_EXE) + " --lcm-log " + log + " > " + out + " 2>&1"),
            0)
      << read_text(out);
  const std::string text = read_text(out);
  std::printf("%s", text.c_str());
  const struct {
    const char* key;
    double truth;
  } expect[] = {
      {"left_wheel_radius", 0.0766}, {"right_wheel_radius", 0.0779}, {"track_width", 0.345}};
  for (const auto& e : expect) {
    double v = NAN, s = NAN;
    ASSERT_TRUE(parse_line(text, e.key, v, s)) << e.key;
    EXPECT_NEAR(v / e.truth, 1.0, 0.01) << e.key;
    EXPECT_GT(s, 0.0) << e.key;
    EXPECT_LT(std::abs(v - e.truth), 5 * s + 1e-5) << e.key << " sigma " << s;
  }
  // Nominal values would be off by more than 1 %: the test can fail.
  EXPECT_GT(std::abs(0.077 / 0.0779 - 1.0), 0.01);
}

TEST(OdometryCalibration, BreezySlamReaderNamesBadLinesAndReadsTheLogs) {
  const std::string bad = out_path("bad.dat");
  {
    std::ofstream f(bad);
    std::string line = "100 0 10 20";
    for (int i = 4; i < 24 + oc::kBreezySlamBeams; ++i) line += " 1000";
    f << line << "\n" << line << "\n";  // line 2: time not increasing
  }
  std::vector<oc::BreezySlamRecord> recs;
  EXPECT_EQ(oc::read_breezyslam_log(bad, recs), bad + ":2: timestamp not increasing");
  {
    std::ofstream f(bad);
    f << "100 0 10 x2 5\n";
  }
  EXPECT_NE(oc::read_breezyslam_log(bad, recs).find(bad + ":1: 5 tokens"), std::string::npos);
  {
    std::ofstream f(bad);
    std::string line = "100 0 10 2q";
    for (int i = 4; i < 24 + oc::kBreezySlamBeams; ++i) line += " 1000";
    f << line << "\n";
  }
  EXPECT_EQ(oc::read_breezyslam_log(bad, recs), bad + ":1: token 3 is not an integer: '2q'");
  EXPECT_EQ(oc::read_breezyslam_log(bad + ".missing", recs), bad + ".missing: cannot open");

  const std::string exp1 = std::string(SEXTANT_SHARED_DATA_DIR) + "/other2d/breezyslam/exp1.dat";
  if (!fs::exists(exp1)) GTEST_SKIP() << "missing " << exp1;
  ASSERT_EQ(oc::read_breezyslam_log(exp1, recs), "");
  ASSERT_EQ(recs.size(), 756u);  // MANIFEST.md
  EXPECT_EQ(recs.front().utime, 212387282);
  EXPECT_EQ(recs.front().left, 29221);
  EXPECT_EQ(recs.front().right, 25178);
  EXPECT_EQ(recs.front().ranges.size(), static_cast<std::size_t>(oc::kBreezySlamBeams));
}
