// The daemon's Intel map (log converter -> lockstep daemon) against the offline tool's
// (sextant-map-from-carmen) on the same beams and poses. With the no-return readings handled
// differently (92.6%): the daemon run (tools/run-main-job) ignored no-return readings
// (--no_return_free_range 0) while the offline tool traces them free up to the max range (that
// saved map equals today's daemon with
// --no_return_free_range 0 cell for cell). With the same settings the two differ only because
// intel-corrected.log.gz has 4 scans out of time order: the log converter sends messages in time
// order, the offline tool integrates in file order, and clamped log-odds updates do not
// commute. With the CARMEN lines time-sorted first, the two maps are identical.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <sextant/io/ros_map.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "map_file_compare.hpp"
#include "sextant/map_tools/grid_compare.hpp"

namespace {
const std::string kOut = SEXTANT_TEST_OUTPUT_DIR;
const std::string kBin = SEXTANT_BINARY_DIR;
const std::string kIntel = std::string(SEXTANT_SHARED_DATA_DIR) + "/radish/intel-corrected.log.gz";
const std::string kMapper = kBin + "/daemons/mapper/sextant-mapper";
const std::string kConvert = kBin + "/tools/logplayer/sextant-log-convert";
const std::string kOffline = kBin + "/tools/map_tools/sextant-map-from-carmen";

std::string read_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
int run(const std::string& cmd, const std::string& log) {
  return std::system((cmd + " > " + log + " 2>&1").c_str());
}

// FLASER lines of a gzip CARMEN log with their ipc_timestamp (field n + 8 after "FLASER").
std::vector<std::pair<double, std::string>> flaser_lines(const std::string& path) {
  std::vector<std::pair<double, std::string>> out;
  gzFile f = gzopen(path.c_str(), "rb");
  if (f == nullptr) return out;
  std::string line;
  char buf[65536];
  while (gzgets(f, buf, sizeof buf) != nullptr) {
    line += buf;
    if (line.empty() || line.back() != '\n') continue;
    std::istringstream is(line);
    std::string tag;
    int n = 0;
    if (is >> tag >> n && tag == "FLASER") {
      std::string tok;
      for (int i = 0; i < n + 6 && is >> tok; ++i) {
      }
      double ipc = 0.0;
      if (is >> ipc) out.emplace_back(ipc, line);
    }
    line.clear();
  }
  gzclose(f);
  return out;
}

}  // namespace

TEST(MapperDaemonVsOffline, IntelMapsAgreeAndDifferOnlyByScanOrder) {
  for (const std::string& p : {kIntel, kMapper, kConvert, kOffline})
    if (!std::filesystem::exists(p)) GTEST_SKIP() << "missing " << p;
  const std::string d = kOut + "/vs_offline";
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d + "/offline");
  std::filesystem::create_directories(d + "/offline_sorted");
  ASSERT_EQ(run(kOffline + " --log " + kIntel + " --out " + d + "/offline/intel.yaml",
                d + "/offline.txt"),
            0)
      << read_all(d + "/offline.txt");
  // The time-sorted copy (stable: equal stamps keep file order).
  auto lines = flaser_lines(kIntel);
  ASSERT_EQ(lines.size(), 910u);
  int backwards = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) backwards += lines[i].first < lines[i - 1].first;
  EXPECT_EQ(backwards, 4) << "intel-corrected: scans whose stamp goes back in time";
  std::stable_sort(lines.begin(), lines.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  {
    std::ofstream sorted(d + "/sorted.log");
    for (const auto& l : lines) sorted << l.second;
  }
  ASSERT_EQ(run(kOffline + " --log " + d + "/sorted.log --out " + d + "/offline_sorted/intel.yaml",
                d + "/sorted.txt"),
            0)
      << read_all(d + "/sorted.txt");

  // The daemon on the converted log, with the offline map's geometry.
  ASSERT_EQ(run(kConvert + " --pose-frame map --channels LIDAR_FRONT,POSE_RECORDED " + kIntel +
                    " " + d + "/intel.lcm",
                d + "/convert.txt"),
            0)
      << read_all(d + "/convert.txt");
  sextant::map_io::GridMap geometry;
  ASSERT_EQ(sextant::map_io::read_ros_map(d + "/offline/intel.yaml", geometry), "");
  std::ostringstream cmd;
  cmd << std::setprecision(17) << kMapper << " --replay_in " << d << "/intel.lcm --replay_out " << d
      << "/out.lcm --snapshot_dir " << d
      << "/snap --snapshot_period 86400 --publish_period 3600 --resolution " << geometry.resolution
      << " --origin_x " << geometry.origin_x << " --origin_y " << geometry.origin_y << " --width "
      << geometry.width << " --height " << geometry.height;
  ASSERT_EQ(run(cmd.str(), d + "/mapper.txt"), 0) << read_all(d + "/mapper.txt");
  EXPECT_NE(read_all(d + "/out.lcm").find("inserted=910 "), std::string::npos);

  // Both write the trinary ROS view (map_view.yaml is the daemon's; map.yaml is raw percent).
  const auto same_order =
      mapper_test::compare_map_files(d + "/snap/map_view.yaml", d + "/offline_sorted/intel.yaml");
  const auto file_order =
      mapper_test::compare_map_files(d + "/snap/map_view.yaml", d + "/offline/intel.yaml");
  std::printf(
      "daemon vs offline (file order): %.6f of %llu known cells; vs offline (time order): %.6f\n",
      file_order.agreement(), static_cast<unsigned long long>(file_order.known_either()),
      same_order.agreement());
  EXPECT_GT(same_order.known_either(), 300000u);
  EXPECT_EQ(same_order.agreement(), 1.0) << "same beams, poses and order must give the same map";
  EXPECT_GE(file_order.agreement(), 0.9999);
}
