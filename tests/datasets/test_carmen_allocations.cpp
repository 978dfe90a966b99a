// The streaming reader reuses its buffers and the caller's record: once warmed up, reading more
// lines of the same shape allocates nothing (README.md claim).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/datasets/carmen_reader.hpp"

namespace ds = sextant::datasets;

TEST(DatasetsAllocations, SteadyStateReadAllocatesNothing) {
  const std::string path = std::string(SEXTANT_SHARED_DATA_DIR) + "/radish/intel.clf.bz2";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  ds::CarmenReader reader(path);
  ds::CarmenRecord rec;
  for (int i = 0; i < 2000; ++i) ASSERT_TRUE(reader.next(rec)) << reader.error().to_string();
  sextant::AllocationScope scope;
  std::size_t lasers = 0;
  for (int i = 0; i < 10000; ++i) {
    ASSERT_TRUE(reader.next(rec));
    lasers += rec.type == ds::RecordType::kLaser;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GT(lasers, 3000u);
}
