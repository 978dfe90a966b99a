// sextant-pointcloud-log: a temp folder of small PCD (ascii + binary) and PLY files written here
// round-trips through the LCM log (points, order, times, ground truth); bad input names the file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <random>
#include <sextant/point_cloud_t.hpp>
#include <sextant/pose3d_t.hpp>
#include <string>
#include <vector>

#include "sextant/pointcloud_log/cloud_sequence.hpp"

namespace fs = std::filesystem;
namespace pl = sextant::pointcloud_log;

namespace {
const std::string kTool =
    std::string(SEXTANT_BINARY_DIR) + "/tools/pointcloud_log/sextant-pointcloud-log";

std::string dir_for_test() {
  const std::string d = std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::remove_all(d);
  fs::create_directories(d + "/clouds");
  return d;
}
std::string read_file(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
int run(const std::string& cmd) {
  const int s = std::system(cmd.c_str());
  return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
}

using Cloud = std::vector<std::array<float, 4>>;  // x y z intensity

Cloud random_cloud(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<float> u(-20.0f, 20.0f);
  Cloud c(static_cast<std::size_t>(n));
  for (auto& p : c) p = {u(rng), u(rng), u(rng), std::abs(u(rng))};
  return c;
}
void write_pcd(const std::string& path, const Cloud& c, bool binary) {
  std::ofstream f(path, std::ios::binary);
  f << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 "
       "4 4\nTYPE F F F F\n"
       "COUNT 1 1 1 1\nWIDTH "
    << c.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << c.size() << "\nDATA "
    << (binary ? "binary" : "ascii") << "\n";
  f.precision(9);
  for (const auto& p : c) {
    if (binary)
      f.write(reinterpret_cast<const char*>(p.data()), 16);
    else
      f << p[0] << ' ' << p[1] << ' ' << p[2] << ' ' << p[3] << '\n';
  }
}
void write_ply(const std::string& path, const Cloud& c) {
  std::ofstream f(path);
  f << "ply\nformat ascii 1.0\nelement vertex " << c.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  f.precision(9);
  for (const auto& p : c) f << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
}

struct Logged {
  std::vector<sextant::point_cloud_t> clouds;
  std::vector<sextant::pose3d_t> truth;
  std::vector<std::int64_t> cloud_event_times;
};
Logged read_back(const std::string& path) {
  Logged out;
  lcm::LogFile log(path, "r");
  EXPECT_TRUE(log.good()) << path;
  if (!log.good()) return out;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel == "POINTS") {
      sextant::point_cloud_t m;
      EXPECT_EQ(m.decode(e->data, 0, e->datalen), e->datalen);
      out.clouds.push_back(m);
      out.cloud_event_times.push_back(e->timestamp);
    } else if (e->channel == "GROUND_TRUTH_3D") {
      sextant::pose3d_t m;
      EXPECT_EQ(m.decode(e->data, 0, e->datalen), e->datalen);
      out.truth.push_back(m);
    }
  }
  return out;
}
}  // namespace

TEST(PointcloudLog, FolderRoundTripsPointsTimesAndTruth) {
  if (!fs::exists(kTool)) GTEST_SKIP() << "missing " << kTool;
  const std::string d = dir_for_test();
  std::mt19937_64 rng(11);
  // Names chosen so that sorting by name matters (written out of order, mixed formats).
  const std::vector<std::string> names = {"scan_002.pcd", "scan_000.pcd", "scan_001.ply",
                                          "scan_003.pcd"};
  std::vector<Cloud> clouds(names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    clouds[k] = random_cloud(rng, 20 + static_cast<int>(k) * 7);
    const std::string p = d + "/clouds/" + names[k];
    if (names[k].ends_with(".ply")) {
      write_ply(p, clouds[k]);
    } else {
      write_pcd(p, clouds[k], k % 2 == 0);
    }
  }
  std::ofstream(d + "/clouds/readme.txt") << "not a cloud\n";
  std::ofstream(d + "/times.txt")
      << "# name seconds\nscan_003.pcd 100.4\nscan_000.pcd 100.1\nscan_001.ply 100.2000005\n"
         "scan_002.pcd 100.3\n";
  std::ofstream(d + "/truth.tum")
      << "0 1 2 3 0 0 0 1\n0 1.5 2 3 0 0 0.7071067811865476 0.7071067811865476\n"
         "0 2 2 3 0 0 0 1\n0 2.5 2 3 0 0 0 1\n";
  const std::string out = d + "/out.lcm";
  ASSERT_EQ(run(kTool + " --timestamps " + d + "/times.txt --poses " + d + "/truth.tum " + d +
                "/clouds " + out + " > " + out + ".txt 2>&1"),
            0)
      << read_file(out + ".txt");
  EXPECT_NE(read_file(out + ".txt").find("cloud 4/4"), std::string::npos) << "progress";
  const Logged got = read_back(out);
  ASSERT_EQ(got.clouds.size(), 4u);
  ASSERT_EQ(got.truth.size(), 4u);
  const std::vector<std::size_t> order = {1, 2, 0, 3};  // scan_000, 001, 002, 003
  const std::vector<std::int64_t> times = {100'100'000, 100'200'001, 100'300'000, 100'400'000};
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& m = got.clouds[k];
    const Cloud& c = clouds[order[k]];
    EXPECT_EQ(m.utime, times[k]);
    EXPECT_EQ(got.cloud_event_times[k], times[k]);
    EXPECT_EQ(m.frame, "lidar");
    ASSERT_EQ(m.npoints, static_cast<int>(c.size()));
    const bool ply = k == 1;
    EXPECT_EQ(m.nintensities, ply ? 0 : m.npoints);
    for (std::size_t i = 0; i < c.size(); ++i) {
      for (int j = 0; j < 3; ++j)
        ASSERT_EQ(m.points[i][static_cast<std::size_t>(j)], c[i][static_cast<std::size_t>(j)])
            << k << " " << i;
      if (!ply) {
        ASSERT_EQ(m.intensities[i], c[i][3]);
      }
    }
    EXPECT_EQ(got.truth[k].utime, times[k]);
    EXPECT_DOUBLE_EQ(got.truth[k].position[0], 1.0 + 0.5 * static_cast<double>(k));
  }
  EXPECT_NEAR(got.truth[1].orientation[0], std::sqrt(0.5), 1e-12);  // w first on the wire
  EXPECT_NEAR(got.truth[1].orientation[3], std::sqrt(0.5), 1e-12);

  // --rate timing instead of a file.
  ASSERT_EQ(run(kTool + " --quiet --rate 4 --start-utime 5000000 " + d + "/clouds " + out +
                " > /dev/null 2>&1"),
            0);
  const Logged rated = read_back(out);
  ASSERT_EQ(rated.clouds.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_EQ(rated.clouds[k].utime, 5'000'000 + static_cast<std::int64_t>(k) * 250'000);
  EXPECT_TRUE(rated.truth.empty());
}

TEST(PointcloudLog, BadInputNamesTheFileAndLine) {
  if (!fs::exists(kTool)) GTEST_SKIP() << "missing " << kTool;
  const std::string d = dir_for_test();
  std::mt19937_64 rng(12);
  write_pcd(d + "/clouds/a.pcd", random_cloud(rng, 5), false);
  write_pcd(d + "/clouds/b.pcd", random_cloud(rng, 5), false);
  const std::string out = d + "/out.lcm", msg = d + "/msg.txt";
  std::ofstream(d + "/times.txt") << "1.0\nabc\n";
  EXPECT_EQ(run(kTool + " --timestamps " + d + "/times.txt " + d + "/clouds " + out + " 2> " + msg),
            1);
  EXPECT_NE(read_file(msg).find("times.txt:2:"), std::string::npos) << read_file(msg);
  std::ofstream(d + "/times.txt") << "2.0\n1.0\n";
  EXPECT_EQ(run(kTool + " --timestamps " + d + "/times.txt " + d + "/clouds " + out + " 2> " + msg),
            1);
  EXPECT_NE(read_file(msg).find("do not increase"), std::string::npos) << read_file(msg);
  std::ofstream(d + "/truth.tum") << "0 1 2 3 0 0 0 1\n";
  EXPECT_EQ(run(kTool + " --poses " + d + "/truth.tum " + d + "/clouds " + out + " 2> " + msg), 1);
  EXPECT_NE(read_file(msg).find("1 poses for 2 clouds"), std::string::npos) << read_file(msg);
  std::ofstream(d + "/clouds/c.pcd") << "VERSION 0.7\nFIELDS x y z\nPOINTS 3\nDATA ascii\n1 2\n";
  EXPECT_EQ(run(kTool + " " + d + "/clouds " + out + " 2> " + msg), 1);
  EXPECT_NE(read_file(msg).find("c.pcd"), std::string::npos) << read_file(msg);
  EXPECT_FALSE(fs::exists(out)) << "no output on error";
  EXPECT_FALSE(fs::exists(out + ".partial")) << "partial output removed";
  EXPECT_EQ(run(kTool + " " + d + "/nonexistent " + out + " 2> " + msg), 1);
  EXPECT_NE(read_file(msg).find("nonexistent"), std::string::npos);
  EXPECT_EQ(run(kTool + " --rate -1 " + d + "/clouds " + out + " 2> " + msg), 2);
  EXPECT_EQ(run(kTool + " --help > " + msg), 0);
  EXPECT_NE(read_file(msg).find("usage: sextant-pointcloud-log"), std::string::npos);
}

TEST(PointcloudLog, SecondsToUtimeIsExact) {
  std::int64_t u = 0;
  ASSERT_TRUE(pl::seconds_to_utime("976052857.337284", u));
  EXPECT_EQ(u, 976052857337284);
  ASSERT_TRUE(pl::seconds_to_utime("1.0000005", u));
  EXPECT_EQ(u, 1000001);  // half away from zero on the 7th digit
  ASSERT_TRUE(pl::seconds_to_utime("12", u));
  EXPECT_EQ(u, 12000000);
  EXPECT_FALSE(pl::seconds_to_utime("1e3", u));
  EXPECT_FALSE(pl::seconds_to_utime("", u));
  EXPECT_FALSE(pl::seconds_to_utime(".", u));
}
