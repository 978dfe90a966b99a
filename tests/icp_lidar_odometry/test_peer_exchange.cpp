// The files through which sextant-lidar-odometry-eval hands its scans to a peer odometry and
// scores the peer's poses (tools/icp_tools/src/peer_exchange.hpp): the binary scan layout, the
// pose table's checks, and, on the first 300 scans of the raw Freiburg-079 log (Radish, CC-BY),
// that the eval's own trajectory given back as a peer scores exactly as the eval's odometry.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "peer_exchange.hpp"

namespace sextant::icp_tools {
namespace {

const std::string kOut = SEXTANT_TEST_OUTPUT_DIR;
const std::string kEval =
    std::string(SEXTANT_BINARY_DIR) + "/tools/icp_tools/sextant-lidar-odometry-eval";
const std::string kRaw = std::string(SEXTANT_SHARED_DATA_DIR) + "/radish/fr079.clf.bz2";
const std::string kCorrected =
    std::string(SEXTANT_SHARED_DATA_DIR) + "/radish/freiburg-079-corrected.log.gz";

std::string test_name() { return ::testing::UnitTest::GetInstance()->current_test_info()->name(); }

std::string write_file(const std::string& text) {
  std::filesystem::create_directories(kOut);
  const std::string path = kOut + "/" + test_name() + ".txt";
  std::ofstream(path) << text;
  return path;
}

// ctest runs each test in its own process, two at a time: one output file per test.
int run(const std::string& args, std::string& output) {
  std::filesystem::create_directories(kOut);
  const std::string log = kOut + "/" + test_name() + ".cmd.out";
  const int rc = std::system(("'" + kEval + "' " + args + " > '" + log + "' 2>&1").c_str());
  std::ifstream in(log);
  output.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return rc;
}

template <typename T>
T take(const std::string& bytes, std::size_t& pos) {
  T v{};
  std::memcpy(&v, bytes.data() + pos, sizeof(T));
  pos += sizeof(T);
  return v;
}

TEST(PeerExchange, ScanRecordLayout) {
  std::ostringstream out;
  write_scan_file_header(out);
  Eigen::Isometry2d pose = Eigen::Isometry2d::Identity();
  pose.linear() = Eigen::Rotation2Dd(-2.5).toRotationMatrix();
  pose.translation() = Eigen::Vector2d(1.25, -3.5);
  const std::vector<Eigen::Vector2d> pts = {{0.5, 0.25}, {-7.0, 81.0}};
  write_scan_record(out, 42, 1234.5, pose, pts);
  const std::string b = out.str();
  ASSERT_EQ(b.size(), 8u + 8 * 6 + 2 * 16);
  EXPECT_EQ(b.substr(0, 8), "SXSCAN2D");
  std::size_t pos = 8;
  EXPECT_EQ(take<std::uint64_t>(b, pos), 42u);
  EXPECT_EQ(take<double>(b, pos), 1234.5);
  EXPECT_EQ(take<double>(b, pos), 1.25);
  EXPECT_EQ(take<double>(b, pos), -3.5);
  EXPECT_NEAR(take<double>(b, pos), -2.5, 1e-15);
  EXPECT_EQ(take<std::uint64_t>(b, pos), 2u);
  for (const auto& p : pts) {
    EXPECT_EQ(take<double>(b, pos), p.x());
    EXPECT_EQ(take<double>(b, pos), p.y());
  }
}

TEST(PeerExchange, PoseTableIsReadByIndex) {
  const std::string path =
      write_file("# raw_index x y theta\n2 5 6 3.5\n\n0 1 2 0.5\n1\t3 4 -7\r\n");
  std::vector<Eigen::Isometry2d> poses;
  ASSERT_EQ(read_pose_table(path, 3, poses), "");
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(poses[0].translation(), Eigen::Vector2d(1, 2));
  EXPECT_EQ(poses[1].translation(), Eigen::Vector2d(3, 4));
  EXPECT_EQ(poses[2].translation(), Eigen::Vector2d(5, 6));
  // 3.5 rad and -7 rad are the same rotations as 3.5 - 2 pi and -7 + 2 pi.
  EXPECT_NEAR(Eigen::Rotation2Dd(poses[2].linear()).smallestAngle(), 3.5 - 2 * M_PI, 1e-12);
  EXPECT_NEAR(Eigen::Rotation2Dd(poses[1].linear()).smallestAngle(), -7 + 2 * M_PI, 1e-12);
}

TEST(PeerExchange, PoseTableErrorsNameTheLineAndField) {
  std::vector<Eigen::Isometry2d> poses;
  struct Case {
    const char* text;
    const char* error;
  };
  const Case cases[] = {
      {"0 1 2 3\n1 1 2\n", ":2: theta missing"},
      {"0 1 2 3\n0 1 2 3\n", ":2: raw_index 0 appears twice"},
      {"0 1 2 3\n5 1 2 3\n", ":2: raw_index 5 is not below the scan count 2"},
      {"-1 1 2 3\n", ":1: raw_index '-1' is not a non-negative integer"},
      {"0 1 nan 3\n", ":1: y 'nan' is not a finite number"},
      {"0 1 2 3x\n", ":1: theta '3x' is not a finite number"},
      {"0 1 2 3 4\n", ":1: more than 4 fields"},
      {"1 1 2 3\n", ": no pose for raw_index 0"},
  };
  for (const auto& c : cases) {
    const std::string path = write_file(c.text);
    const std::string e = read_pose_table(path, 2, poses);
    EXPECT_NE(e.find(path + c.error), std::string::npos) << c.text << " -> " << e;
  }
  EXPECT_NE(read_pose_table(kOut + "/does-not-exist.txt", 2, poses).find("cannot open"),
            std::string::npos);
}

// The lidar and peer lines of one segment length as printed: {lidar segments, t, h, peer
// segments, t, h, peer / lidar t, h}; empty if a line is missing. (Parsed with sscanf, not
// <regex>: GCC 12 warns inside <regex> under the -O1 sanitizer build.)
std::vector<double> segment_numbers(const std::string& out, const std::string& length) {
  const double want = std::stod(length);
  std::vector<double> lidar, peer;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    double l = 0, n = 0, t = 0, h = 0, rt = 0, rh = 0;
    if (lidar.empty() &&
        std::sscanf(line.c_str(), "segment %lf m (%lf segments): lidar %lf m %lf deg", &l, &n, &t,
                    &h) == 4 &&
        l == want) {
      lidar = {n, t, h};
    } else if (peer.empty() &&
               std::sscanf(line.c_str(), "peer segment %lf m (%lf segments): peer %lf m %lf deg",
                           &l, &n, &t, &h) == 4 &&
               l == want) {
      const auto r = line.find("ratio to lidar t ");
      if (r != std::string::npos &&
          std::sscanf(line.c_str() + r, "ratio to lidar t %lf h %lf", &rt, &rh) == 2)
        peer = {n, t, h, rt, rh};
    }
  }
  if (lidar.empty() || peer.empty()) return {};
  lidar.insert(lidar.end(), peer.begin(), peer.end());
  return lidar;
}

TEST(PeerExchange, OwnTrajectoryAsPeerScoresLikeTheOdometryAndScansMatchTheLog) {
  if (!std::filesystem::exists(kRaw) || !std::filesystem::exists(kCorrected))
    GTEST_SKIP() << "missing " << kRaw << " or " << kCorrected;
  ASSERT_TRUE(std::filesystem::exists(kEval))
      << "missing " << kEval << " (a dependency of this test)";
  const std::string traj = kOut + "/own.traj", scans = kOut + "/own.scans";
  std::string out;
  ASSERT_EQ(run("--limit 300 --trajectory " + traj + " --scans-out " + scans + " " + kRaw + " " +
                    kCorrected,
                out),
            0)
      << out;
  ASSERT_EQ(run("--limit 300 --peer-trajectory " + traj + " " + kRaw + " " + kCorrected, out), 0)
      << out;
  for (const char* length : {"1.0", "10.0"}) {
    const auto v = segment_numbers(out, length);
    ASSERT_EQ(v.size(), 8u) << out;
    EXPECT_GT(v[0], 10) << "segments";
    EXPECT_EQ(v[0], v[3]) << "segment count";
    EXPECT_GT(v[1], 0.0);
    EXPECT_EQ(v[1], v[4]) << "translation as printed";
    EXPECT_EQ(v[2], v[5]) << "heading as printed";
    EXPECT_EQ(v[6], 1.0);
    EXPECT_EQ(v[7], 1.0);
  }
  // The scan file: 300 records in file order, indices 0..299, each within the log's range.
  std::ifstream in(scans, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GE(b.size(), 8u);
  EXPECT_EQ(b.substr(0, 8), "SXSCAN2D");
  std::size_t pos = 8, records = 0, points = 0;
  double last_stamp = 0.0;
  while (pos + 48 <= b.size()) {
    EXPECT_EQ(take<std::uint64_t>(b, pos), records);
    const double stamp = take<double>(b, pos);
    EXPECT_GT(stamp, 0.0);
    last_stamp = stamp;
    pos += 3 * sizeof(double);
    const auto n = take<std::uint64_t>(b, pos);
    ASSERT_LE(n, 1000u);
    ASSERT_LE(pos + n * 16, b.size());
    for (std::uint64_t k = 0; k < n; ++k) {
      const double x = take<double>(b, pos), y = take<double>(b, pos);
      EXPECT_LT(std::hypot(x, y), 81.8);  // no-return beams (>= 81.8 m) are dropped
    }
    points += n;
    ++records;
  }
  EXPECT_EQ(pos, b.size());
  EXPECT_EQ(records, 300u);
  EXPECT_GT(points, 300u * 100u);
  EXPECT_GT(last_stamp, 0.0);
  // A bad peer file is refused before the run, naming the line.
  const std::string bad = write_file("0 1 2\n");
  EXPECT_EQ(run("--limit 300 --peer-trajectory " + bad + " " + kRaw + " " + kCorrected, out),
            1 << 8);
  EXPECT_NE(out.find(bad + ":1: theta missing"), std::string::npos) << out;
}

// The eval's command line (no data needed): --help lists the options from its parameter table;
// a bad value or a missing log exits 2 naming the flag or argument before any file is read.
TEST(PeerExchange, EvalCommandLine) {
  ASSERT_TRUE(std::filesystem::exists(kEval))
      << "missing " << kEval << " (a dependency of this test)";
  std::string out;
  EXPECT_EQ(run("--help", out), 0) << out;
  EXPECT_NE(out.find("usage: sextant-lidar-odometry-eval [options] <raw_log> <corrected_log>"),
            std::string::npos)
      << out;
  for (const char* flag : {"--peer-trajectory=", "--scans-out=", "--fusion=", "--segments="})
    EXPECT_NE(out.find(flag), std::string::npos) << flag;
  EXPECT_EQ(run("--segments 1,x a.clf b.log", out), 2 << 8) << out;
  EXPECT_NE(out.find("--segments: 'x' is not a positive number"), std::string::npos) << out;
  EXPECT_EQ(run("--prediction wheels a.clf b.log", out), 2 << 8) << out;
  EXPECT_NE(out.find("--prediction: value 'wheels' is not one of odom|constvel"), std::string::npos)
      << out;
  EXPECT_EQ(run("a.clf", out), 2 << 8) << out;
  EXPECT_NE(out.find("missing <corrected_log>"), std::string::npos) << out;
}

}  // namespace
}  // namespace sextant::icp_tools
