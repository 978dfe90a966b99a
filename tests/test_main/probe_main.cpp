// Three tests for test_test_main: one skipped for a missing shared-data file, one skipped for
// another reason, one passing.
#include <gtest/gtest.h>

#include <string>

TEST(Probe, SkipsForMissingData) {
  GTEST_SKIP() << "missing " << SEXTANT_SHARED_DATA_DIR << "/radish/no_such_log.clf";
}
TEST(Probe, SkipsForAnotherReason) { GTEST_SKIP() << "unshare -n not permitted here"; }
TEST(Probe, Passes) { SUCCEED(); }
