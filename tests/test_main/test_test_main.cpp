// tests/common/test_main.cpp: with CI=true a test skipped for a missing file of
// SEXTANT_SHARED_DATA_DIR fails and the failure names the file; other skips stay skips; without
// CI=true the missing data is a skip.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "../common/child_process.hpp"

namespace {

sextant::testing::ChildExit probe(const char* ci, const std::string& tag) {
  std::filesystem::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  // The probe's own stdout holds gtest's report: send it to stderr for the check.
  const std::string sh = std::string(ci) + " " + PROBE_EXE + " 1>&2";
  return sextant::testing::run_child_process(
      {"/bin/sh", "-c", sh}, std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" + tag + ".stderr");
}

TEST(TestMain, MissingDataFailsOnlyWithCiTrue) {
  const std::string file = std::string(SEXTANT_SHARED_DATA_DIR) + "/radish/no_such_log.clf";
  const auto ci = probe("CI=true", "ci");
  EXPECT_EQ(ci.code, 1) << ci.err;
  EXPECT_NE(ci.err.find("CI=true: a required data file is missing (missing " + file + ")"),
            std::string::npos)
      << ci.err;
  EXPECT_NE(ci.err.find("[  FAILED  ] Probe.SkipsForMissingData"), std::string::npos) << ci.err;
  EXPECT_EQ(ci.err.find("[  FAILED  ] Probe.SkipsForAnotherReason"), std::string::npos) << ci.err;
  for (const char* env : {"env -u CI", "CI=false"}) {
    const auto local = probe(env, "local");
    EXPECT_EQ(local.code, 0) << env << "\n" << local.err;
    EXPECT_NE(local.err.find("[  SKIPPED ] Probe.SkipsForMissingData"), std::string::npos)
        << local.err;
  }
}

}  // namespace
