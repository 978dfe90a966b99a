// Every executable that reads LCM event logs, run on a log whose second event claims a data
// length of 0x7FFFFFFF (liblcm's reader crashed on it): each must exit by itself, with a
// failure code and a message naming the byte offset of the bad event.
#include <gtest/gtest.h>
#include <lcm/eventlog.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../common/child_process.hpp"

namespace {

std::string out_path(const std::string& name) {
  std::filesystem::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  return std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" + name;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

using Result = sextant::testing::ChildExit;

Result run(const std::vector<std::string>& argv, const std::string& tag) {
  return sextant::testing::run_child_process(argv, out_path(tag + ".stderr"));
}

// Three small events; the second one's data length field is then set to 0x7FFFFFFF.
// Returns the byte offset of that event.
std::uint64_t write_hostile_log(const std::string& path) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  EXPECT_NE(log, nullptr);
  std::uint64_t second = 0;
  std::uint64_t at = 0;
  for (int i = 0; i < 3; ++i) {
    std::string channel = "UNUSED_" + std::to_string(i);
    std::vector<std::uint8_t> data(16, static_cast<std::uint8_t>(i));
    lcm_eventlog_event_t ev{};
    ev.timestamp = 1'000'000 + i * 100'000;
    ev.channellen = static_cast<std::int32_t>(channel.size());
    ev.datalen = static_cast<std::int32_t>(data.size());
    ev.channel = channel.data();
    ev.data = data.data();
    EXPECT_EQ(lcm_eventlog_write_event(log, &ev), 0);
    if (i == 1) second = at;
    at += 28 + channel.size() + data.size();
  }
  lcm_eventlog_destroy(log);
  std::string bytes = bytes_of(path);
  const char hostile[4] = {0x7f, static_cast<char>(0xff), static_cast<char>(0xff),
                           static_cast<char>(0xff)};
  bytes.replace(second + 24, 4, hostile, 4);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  return second;
}

class HostileLog : public ::testing::Test {
 protected:
  void SetUp() override { offset_ = write_hostile_log(log_); }
  Result expect_clean_failure(const std::vector<std::string>& argv, const std::string& tag) {
    const Result r = run(argv, tag);
    EXPECT_TRUE(r.exited) << tag << " did not exit by itself (crash or hang)\n" << r.err;
    EXPECT_TRUE(r.code == 1 || r.code == 2) << tag << " exit code " << r.code << "\n" << r.err;
    EXPECT_NE(r.err.find(log_ + ": truncated or corrupt event at byte " + std::to_string(offset_)),
              std::string::npos)
        << tag << ": stderr does not name the offset\n"
        << r.err;
    return r;
  }
  std::string log_ = out_path("hostile.lcmlog");
  std::uint64_t offset_ = 0;
};

// Timestamp of the last event of an LCM log (liblcm reads the daemons' valid output logs).
std::int64_t last_timestamp(const std::string& path) {
  std::int64_t t = -1;
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  if (log == nullptr) return t;
  while (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(log)) {
    t = ev->timestamp;
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  return t;
}

TEST_F(HostileLog, DaemonsInLockstepReportTheOffsetAndGoOnAfterIt) {
  struct Daemon {
    const char* exe;
    const char* tag;
    std::vector<std::string> args;  // what the daemon needs to start without data files
  };
  const Daemon daemons[] = {
      {SEXTANT_MAPPER_EXE, "mapper", {}},
      {SEXTANT_LOCALIZER_EXE, "localizer", {}},
      {SEXTANT_ICP_ODOMETRY_EXE, "icp_odometry", {}},
      {SEXTANT_TRACKER_EXE, "tracker", {"--camera_in=", "--detections_in=REMOTE_DETECTIONS"}}};
  for (const Daemon& d : daemons) {
    const std::string tag = d.tag;
    const std::string out = out_path(tag + "_out.lcmlog");
    std::vector<std::string> argv = {d.exe, "--replay_in", log_, "--replay_out", out};
    argv.insert(argv.end(), d.args.begin(), d.args.end());
    const Result r = expect_clean_failure(argv, tag);
    EXPECT_EQ(r.code, 1) << tag;
    // The reader resynchronised on the third event: the final status carries its log time.
    EXPECT_EQ(last_timestamp(out), 1'200'000) << tag;
  }
}

TEST_F(HostileLog, ConverterFailsAndLeavesNoOutput) {
  const std::string out = out_path("converted.lcmlog");
  expect_clean_failure({SEXTANT_LOG_CONVERT_EXE, log_, out}, "log_convert");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(HostileLog, PlayerFails) {
  expect_clean_failure(
      {SEXTANT_LOGPLAYER_EXE, "--lcm-url", "memq://", "--speed", "0", "--no-keyboard", log_},
      "logplayer");
}

TEST_F(HostileLog, DiffFails) {
  expect_clean_failure({SEXTANT_LCMLOG_DIFF_EXE, log_, log_}, "lcmlog_diff");
}

TEST_F(HostileLog, LocalizerTumFails) {
  expect_clean_failure({SEXTANT_LOCALIZER_TUM_EXE, log_, out_path("poses.tum")}, "localizer_tum");
}

}  // namespace
