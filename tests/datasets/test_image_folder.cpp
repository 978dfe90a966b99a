#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "sextant/datasets/image_folder.hpp"

namespace ds = sextant::datasets;

namespace {
std::string data(const std::string& rel) { return std::string(SEXTANT_SHARED_DATA_DIR) + "/" + rel; }
}  // namespace

TEST(DatasetsImageFolder, TestingFolderTimesAndPngSize) {
  const std::string dir = data("course/w2/testing");
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "missing " << dir;
  ds::ImageFolder f;
  ASSERT_EQ(ds::read_image_folder(dir, f), "");
  ASSERT_EQ(f.frames.size(), 81u);
  // times.csv: header t_unix_s, first row 1452027421.678720, second 1452027421.712150
  EXPECT_EQ(f.frames[0].utime, 1452027421678720);
  EXPECT_EQ(f.frames[1].utime, 1452027421712150);
  EXPECT_NE(f.frames[0].path.find("frames/001.png"), std::string::npos);
  std::ifstream in(f.frames[0].path, std::ios::binary);
  std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
  int w = 0, h = 0;
  ASSERT_TRUE(ds::png_size(bytes, w, h));
  EXPECT_EQ(w, 160);  // `file` says: PNG image data, 160 x 120
  EXPECT_EQ(h, 120);
  bytes[1] = 'X';
  EXPECT_FALSE(ds::png_size(bytes, w, h));
}

TEST(DatasetsImageFolder, CountMismatchStrictVsLenient) {
  const std::string dir = data("course/w2/training5");
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "missing " << dir;
  ds::ImageFolder f;
  std::string err = ds::read_image_folder(dir, f);
  EXPECT_NE(err.find("ball.csv: 23 timestamps for 56 frames"), std::string::npos) << err;
  ASSERT_EQ(ds::read_image_folder(dir, f, ds::ReadPolicy::kLenient), "");
  EXPECT_EQ(f.frames.size(), 23u);
  EXPECT_EQ(f.stats.skipped_lines, 33u);
  EXPECT_EQ(f.frames[0].utime, 1452028742763132);  // ball.csv first row
}

TEST(DatasetsImageFolder, MissingFolder) {
  ds::ImageFolder f;
  std::string err = ds::read_image_folder(std::string(SEXTANT_TEST_OUTPUT_DIR) + "/nope", f);
  EXPECT_NE(err.find("nope/frames: not a directory"), std::string::npos) << err;
}
