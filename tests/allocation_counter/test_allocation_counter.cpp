#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"

namespace {

TEST(AllocationCounter, CountsOperatorNew) {
  sextant::AllocationScope scope;
  auto p = std::make_unique<int>(3);
  EXPECT_EQ(scope.count(), 1u);
  auto v = std::make_unique<double[]>(100);
  EXPECT_EQ(scope.count(), 2u);
}

TEST(AllocationCounter, CountsVectorGrowthButNotReuse) {
  std::vector<int> v;
  v.reserve(64);
  sextant::AllocationScope scope;
  for (int i = 0; i < 64; ++i) v.push_back(i);
  v.clear();
  for (int i = 0; i < 64; ++i) v.push_back(i);
  EXPECT_EQ(scope.count(), 0u);
  v.push_back(1);  // beyond capacity: must reallocate
  EXPECT_GE(scope.count(), 1u);
}

TEST(AllocationCounter, CountsMallocWhenInterposed) {
  if (!sextant::malloc_interposed())
    GTEST_SKIP() << "sanitizer build: malloc belongs to the sanitizer";
  sextant::AllocationScope scope;
  void* volatile p = std::malloc(32);
  std::free(p);
  EXPECT_EQ(scope.count(), 1u);
}

// Starts a thread that allocates 11 blocks (10 strings and their vector) and joins it; returns
// what that thread's own scope counted.
std::uint64_t allocations_on_another_thread() {
  std::uint64_t other = 0;
  std::thread t([&] {
    sextant::AllocationScope inner;
    std::vector<std::string> s(10, std::string(100, 'x'));
    other = inner.count();
  });
  t.join();
  return other;
}

TEST(AllocationCounter, IsPerThread) {
  sextant::AllocationScope scope;
  const std::uint64_t other = allocations_on_another_thread();
  EXPECT_GE(other, 11u);
  // Starting a thread allocates its control block here, but not what the thread allocated.
  EXPECT_LT(scope.count(), other);
}

TEST(AllocationCounter, ProcessCountIncludesOtherThreads) {
  sextant::AllocationScope scope;
  const std::uint64_t other = allocations_on_another_thread();
  EXPECT_GE(other, 11u);
  EXPECT_GE(scope.process_count(), scope.count() + other);
}

}  // namespace
