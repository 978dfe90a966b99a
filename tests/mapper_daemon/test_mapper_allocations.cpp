// Allocation accounting of the mapper daemon over all its threads: a lockstep replay with the
// grid's insertion helper thread on (grid_threads 2) makes no steady-state allocation on any
// thread, and a positive control, clouds whose rays outgrow the octree workers' key buffers
// after the warm-up, must show allocations, some of them on the workers.
#include <gtest/gtest.h>
#include <lcm/eventlog.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <optional>
#include <sextant/daemon_status_t.hpp>
#include <sextant/point_cloud_t.hpp>
#include <sextant/pose3d_t.hpp>
#include <string>
#include <vector>

#include "room_log.hpp"
#include "status_log.hpp"

using mapper_test::detail_value;
using mapper_test::last_status;
using mapper_test::make_cloud_log;

namespace {
const std::string kOut = SEXTANT_TEST_OUTPUT_DIR;
const std::string kExe = std::string(SEXTANT_BINARY_DIR) + "/daemons/mapper/sextant-mapper";

}  // namespace

TEST(MapperDaemonAllocations, SteadyStateAllocatesNothingOnAnyThread) {
  ASSERT_TRUE(std::filesystem::exists(kExe)) << "missing " << kExe;
  const std::string d = kOut + "/allocations_2d";
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  mapper_test::make_log(d + "/room.lcm", 0, 600);
  // Two insertion threads: the helper thread traces half of every scan's beams.
  const std::string cmd = kExe + " --replay_in " + d + "/room.lcm --replay_out " + d +
                          "/out.lcm --origin_x -2 --origin_y -2 --width 200 --height 160"
                          " --grid_threads 2 --publish_period 5 --status_period 10 > " +
                          d + "/log.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const auto s = last_status(d + "/out.lcm");
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(detail_value(s->detail, "inserted"), 600) << s->detail;
  EXPECT_GT(s->processed, 1000);
  EXPECT_EQ(s->steady_state_allocations, 0) << s->detail;
  EXPECT_EQ(s->detail.find("alloc_other_threads"), std::string::npos) << s->detail;
}

TEST(MapperDaemonAllocations, CloudsOutgrowingTheWorkersBuffersShowAsAllocations) {
  ASSERT_TRUE(std::filesystem::exists(kExe)) << "missing " << kExe;
  const std::string d = kOut + "/allocations_3d";
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  make_cloud_log(d + "/clouds.lcm", 12, 2);
  const std::string run = kExe + " --replay_in " + d + "/clouds.lcm --replay_out " + d +
                          "/out.lcm --width 10 --height 10 --octree_resolution 0.1"
                          " --octree_threads 2 --octree_mode exact --alloc_warmup 10"
                          " --octomap_period 3600 --status_period 100 > " +
                          d + "/log.txt 2>&1";
  ASSERT_EQ(std::system(run.c_str()), 0);
  const auto s = last_status(d + "/out.lcm");
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(detail_value(s->detail, "clouds_inserted"), 14) << s->detail;
  EXPECT_GT(s->steady_state_allocations, 0) << s->detail;
  // The workers' key lists and hash shards grow on the workers themselves.
  const std::int64_t others = detail_value(s->detail, "alloc_other_threads");
  EXPECT_GT(others, 0) << s->detail;
  EXPECT_LE(others, s->steady_state_allocations);
  std::printf(
      "positive control: %lld steady-state allocations, %lld of them on the octree workers\n",
      static_cast<long long>(s->steady_state_allocations), static_cast<long long>(others));
}
