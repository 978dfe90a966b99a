// Daemon start-up on hostile files and sizes, through the executables: each case must end with
// exit code 2 (1 for the converter's input) and a message naming the file or parameter, never
// with a crash, a hang, or a run that silently ignores the problem.
#include <gtest/gtest.h>
#include <lcm/eventlog.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../common/child_process.hpp"

namespace fs = std::filesystem;

namespace {

std::string out_path(const std::string& name) {
  fs::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  return std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" + name;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

sextant::testing::ChildExit run(const std::vector<std::string>& argv, const std::string& tag,
                                const sextant::testing::ChildOptions& opt = {}) {
  // Named after the test too: ctest runs the test cases of this file in parallel.
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  return sextant::testing::run_child_process(argv, out_path(test + "_" + tag + ".stderr"), opt);
}

// A valid log of two events on a channel no daemon reads.
std::string small_log(const std::string& name) {
  const std::string path = out_path(name);
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  EXPECT_NE(log, nullptr);
  for (int i = 0; i < 2; ++i) {
    char channel[] = "UNUSED";
    unsigned char data[8] = {};
    lcm_eventlog_event_t ev{};
    ev.timestamp = 1'000'000 + i;
    ev.channellen = 6;
    ev.datalen = 8;
    ev.channel = channel;
    ev.data = data;
    EXPECT_EQ(lcm_eventlog_write_event(log, &ev), 0);
  }
  lcm_eventlog_destroy(log);
  return path;
}

struct DaemonExe {
  const char* exe;
  const char* tag;
  std::vector<std::string> args;  // what the daemon needs to start without data files
};
const std::vector<DaemonExe>& daemons() {
  static const std::vector<DaemonExe> d = {
      {SEXTANT_MAPPER_EXE, "mapper", {}},
      {SEXTANT_LOCALIZER_EXE, "localizer", {}},
      {SEXTANT_ICP_ODOMETRY_EXE, "icp_odometry", {}},
      {SEXTANT_TRACKER_EXE, "tracker", {"--camera_in=", "--detections_in=REMOTE_DETECTIONS"}},
      {SEXTANT_ODOMETRY_EXE, "odometry", {}}};
  return d;
}

void expect_exit(const sextant::testing::ChildExit& r, int code, const std::string& message,
                 const std::string& tag) {
  EXPECT_TRUE(r.exited) << tag << ": crashed or hung\n" << r.err;
  EXPECT_EQ(r.code, code) << tag << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << tag << ": expected '" << message << "'\n"
                                                    << r.err;
}

TEST(DaemonStartup, ConfigThatIsNotABoundedRegularFileIsRefused) {
  const std::string log = small_log("config_cases.lcmlog");
  const std::string dir = out_path("config_dir");
  fs::create_directories(dir);
  const std::string big = out_path("big.conf");
  std::ofstream(big) << std::string((1 << 20) + 1, '#');
  struct Case {
    std::string config, message;
  };
  const Case cases[] = {
      {"/dev/zero", "/dev/zero: config file is not a regular file"},
      {dir, dir + ": config file is not a regular file"},
      {big, big + ": config file larger than 1048576 bytes"},
  };
  for (const DaemonExe& d : daemons()) {
    for (const Case& c : cases) {
      std::vector<std::string> argv = {d.exe, "--config", c.config, "--replay_in", log};
      argv.insert(argv.end(), d.args.begin(), d.args.end());
      expect_exit(run(argv, d.tag), 2, c.message, std::string(d.tag) + " --config " + c.config);
    }
  }
}

TEST(DaemonStartup, ReplayOutputThatIsTheInputIsRefusedBeforeWriting) {
  const std::string log = small_log("same_file.lcmlog");
  const std::string link = out_path("same_file_link.lcmlog");
  fs::remove(link);
  fs::create_symlink(log, link);
  const std::string before = bytes_of(log);
  for (const DaemonExe& d : daemons()) {
    for (const std::string& out : {log, link}) {
      std::vector<std::string> argv = {d.exe, "--replay_in", log, "--replay_out", out};
      argv.insert(argv.end(), d.args.begin(), d.args.end());
      expect_exit(run(argv, d.tag), 2, "parameter 'replay_out': '" + out + "' is the input log",
                  d.tag);
      EXPECT_EQ(bytes_of(log), before) << d.tag << ": the input log was changed";
    }
  }
  // A different file is accepted (the check compares files, not the strings).
  const std::string other = out_path("same_file_out.lcmlog");
  const DaemonExe& m = daemons().front();
  const auto r = run({m.exe, "--replay_in", log, "--replay_out", other}, "mapper_other");
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST(DaemonStartup, GridThatDoesNotFitInMemoryIsAConfigurationError) {
#ifdef SEXTANT_SANITIZE
  GTEST_SKIP() << "ASan reports a failed allocation itself instead of throwing std::bad_alloc";
#else
  const std::string log = small_log("big_grid.lcmlog");
  sextant::testing::ChildOptions limited;
  limited.address_space_bytes = 2ull << 30;  // 40000 x 40000 cells need ~4.8 GB
  const auto r =
      run({SEXTANT_MAPPER_EXE, "--width", "40000", "--height", "40000", "--replay_in", log},
          "mapper_big_grid", limited);
  expect_exit(r, 2, "mapper: out of memory at start-up (std::bad_alloc)", "mapper 40000 x 40000");
  // Control: the default grid starts and replays under the same limit.
  const auto ok = run({SEXTANT_MAPPER_EXE, "--replay_in", log}, "mapper_default_grid", limited);
  EXPECT_EQ(ok.code, 0) << ok.err;
#endif
}

TEST(DaemonStartup, SnapshotDirThatIsAFileIsAConfigurationError) {
  const std::string log = small_log("snapshot_file.lcmlog");
  const std::string file = out_path("snapshot_is_a_file");
  std::ofstream(file) << "not a folder";
  expect_exit(
      run({SEXTANT_MAPPER_EXE, "--replay_in", log, "--snapshot_dir", file}, "mapper_snapshot_file"),
      2, "snapshot_dir: '" + file + "' exists and is not a directory", "mapper");
  EXPECT_EQ(bytes_of(file), "not a folder");
}

TEST(DaemonStartup, MapperRemovesTemporariesOfAnInterruptedSaveAndNothingElse) {
  const std::string log = small_log("stale.lcmlog");
  const fs::path dir = out_path("stale_snapshot");
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / ".map.pgm.tmp.Ab12Cd") << "partial";  // write_file_atomically's pattern
  std::ofstream(dir / ".map3d.ot.tmp.zz99ZZ") << "partial";
  std::ofstream(dir / "notes.txt") << "mine";
  std::ofstream(dir / ".notes.tmp") << "mine";
  const auto r =
      run({SEXTANT_MAPPER_EXE, "--replay_in", log, "--snapshot_dir", dir.string()}, "mapper_stale");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("removed 2 temporary files of an interrupted save"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / ".map.pgm.tmp.Ab12Cd"));
  EXPECT_FALSE(fs::exists(dir / ".map3d.ot.tmp.zz99ZZ"));
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
  EXPECT_TRUE(fs::exists(dir / ".notes.tmp"));
}

TEST(DaemonStartup, ConverterInputWithoutLineBreaksEndsWithAnError) {
  const std::string out = out_path("zero.lcmlog");
  fs::remove(out);
  const auto r = run({SEXTANT_LOG_CONVERT_EXE, "/dev/zero", out}, "convert_dev_zero");
  expect_exit(r, 1, "/dev/zero:1: line longer than 1048576 bytes", "sextant-log-convert");
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
