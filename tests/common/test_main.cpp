// main() of every sextant_test(): GoogleTest's main, plus one rule for data-driven tests.
//
// Tests that read the shared datasets skip, naming the missing file, when SEXTANT_SHARED_DATA_DIR
// (a CMake cache variable) does not hold it, so that a checkout without the data still builds
// and tests. ctest counts a skip as a pass, so with CI=true in the environment such a skip is
// turned into a failure that names the file: CI never goes green without the real data.
// A skip counts as "missing data" when its message names a path under SEXTANT_SHARED_DATA_DIR.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

namespace {

bool ci_requires_data() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::strcmp(ci, "true") == 0;
}

bool names_shared_data(const std::string& message) {
  const std::string dir = SEXTANT_SHARED_DATA_DIR;
  const std::string normal = std::filesystem::path(dir).lexically_normal().string();
  return message.find(dir) != std::string::npos ||
         (!normal.empty() && message.find(normal) != std::string::npos);
}

class MissingDataFailsInCi final : public ::testing::EmptyTestEventListener {
  void OnTestStart(const ::testing::TestInfo& /*info*/) override { skip_.clear(); }
  void OnTestPartResult(const ::testing::TestPartResult& r) override {
    if (r.skipped() && names_shared_data(r.message())) skip_ = r.message();
  }
  void OnTestEnd(const ::testing::TestInfo& /*info*/) override {
    if (skip_.empty()) return;
    const std::string why = skip_;
    skip_.clear();
    ADD_FAILURE() << "CI=true: a required data file is missing (" << why
                  << "); SEXTANT_SHARED_DATA_DIR = " << SEXTANT_SHARED_DATA_DIR;
  }
  std::string skip_;
};

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (ci_requires_data())
    ::testing::UnitTest::GetInstance()->listeners().Append(new MissingDataFailsInCi);
  return RUN_ALL_TESTS();
}
