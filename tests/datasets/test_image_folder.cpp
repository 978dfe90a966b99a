#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "sextant/datasets/image_folder.hpp"

namespace ds = sextant::datasets;

namespace {
std::string data(const std::string& rel) {
  return std::string(SEXTANT_SHARED_DATA_DIR) + "/" + rel;
}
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

TEST(DatasetsImageFolder, ShortTimeFileStampsTheRestAtTheMedianInterval) {
  const std::string dir = data("course/w2/training5");
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "missing " << dir;
  // Independent oracle: the csv rows parsed here, their median interval, then extrapolation.
  std::ifstream csv(dir + "/ball.csv");
  std::string line;
  std::getline(csv, line);  // header
  std::vector<std::int64_t> t;
  while (std::getline(csv, line)) {
    const std::string s = line.substr(0, line.find(','));
    const std::size_t dot = s.find('.');
    std::string frac = s.substr(dot + 1);
    frac.resize(6, '0');
    t.push_back(std::stoll(s.substr(0, dot)) * 1000000 + std::stoll(frac));
  }
  ASSERT_EQ(t.size(), 23u);
  std::vector<std::int64_t> d;
  for (std::size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  std::sort(d.begin(), d.end());
  const std::int64_t median = d[d.size() / 2];
  for (ds::ReadPolicy policy : {ds::ReadPolicy::kStrict, ds::ReadPolicy::kLenient}) {
    ds::ImageFolder f;
    ASSERT_EQ(ds::read_image_folder(dir, f, policy), "");
    ASSERT_EQ(f.frames.size(), 56u);  // the whole folder
    EXPECT_EQ(f.extrapolated_frames, 33u);
    EXPECT_EQ(f.frame_interval_us, median);
    EXPECT_EQ(f.stats.skipped_lines, 0u);
    for (std::size_t k = 0; k < 23; ++k) EXPECT_EQ(f.frames[k].utime, t[k]) << k;
    for (std::size_t k = 23; k < 56; ++k)
      EXPECT_EQ(f.frames[k].utime, t[22] + static_cast<std::int64_t>(k - 22) * median) << k;
    EXPECT_NE(f.frames[55].path.find("frames/056.png"), std::string::npos);
  }
  // training5 runs at ~29.9 Hz: the median interval is one frame period.
  EXPECT_NEAR(static_cast<double>(median), 1e6 / 29.9, 100.0);
}

namespace {
// A folder of `frames` empty-but-named PNG files and a times.csv with `rows` given times.
std::string make_folder(const std::string& name, int frames, const std::vector<std::string>& rows) {
  const std::filesystem::path root = std::filesystem::path(SEXTANT_TEST_OUTPUT_DIR) / name;
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root / "frames");
  for (int i = 1; i <= frames; ++i) {
    char n[16];
    std::snprintf(n, sizeof n, "%03d.png", i);
    std::ofstream(root / "frames" / n) << "x";
  }
  std::ofstream csv(root / "times.csv");
  csv << "t_unix_s\n";
  for (const auto& r : rows) csv << r << "\n";
  return root.string();
}
}  // namespace

TEST(DatasetsImageFolder, ShortTimeFileMedianIgnoresADroppedFrameGap) {
  // Intervals 0.1, 0.1, 0.5 (a gap), 0.1: median 0.1 s; frames 6 and 7 follow at 0.1 s steps.
  const std::string dir = make_folder("folder_gap", 7, {"10.0", "10.1", "10.2", "10.7", "10.8"});
  ds::ImageFolder f;
  ASSERT_EQ(ds::read_image_folder(dir, f), "");
  ASSERT_EQ(f.frames.size(), 7u);
  EXPECT_EQ(f.frame_interval_us, 100000);
  EXPECT_EQ(f.extrapolated_frames, 2u);
  EXPECT_EQ(f.frames[5].utime, 10900000);
  EXPECT_EQ(f.frames[6].utime, 11000000);
}

TEST(DatasetsImageFolder, ShortTimeFileWithoutAFrameRateIsAnError) {
  ds::ImageFolder f;
  std::string err = ds::read_image_folder(make_folder("folder_one_row", 3, {"10.0"}), f);
  EXPECT_NE(err.find("times.csv: 1 timestamps for 3 frames"), std::string::npos) << err;
  EXPECT_NE(err.find("at least 2 increasing timestamps"), std::string::npos) << err;
  err = ds::read_image_folder(make_folder("folder_flat", 4, {"10.0", "10.0", "10.0"}), f);
  EXPECT_NE(err.find("at least 2 increasing timestamps"), std::string::npos) << err;
}

TEST(DatasetsImageFolder, MoreRowsThanFramesStrictVsLenient) {
  const std::string dir = make_folder("folder_long", 2, {"10.0", "10.1", "10.2"});
  ds::ImageFolder f;
  std::string err = ds::read_image_folder(dir, f);
  EXPECT_NE(err.find("times.csv: 3 timestamps for 2 frames"), std::string::npos) << err;
  ASSERT_EQ(ds::read_image_folder(dir, f, ds::ReadPolicy::kLenient), "");
  ASSERT_EQ(f.frames.size(), 2u);
  EXPECT_EQ(f.stats.skipped_lines, 1u);
  EXPECT_EQ(f.extrapolated_frames, 0u);
  EXPECT_EQ(f.frames[1].utime, 10100000);
}

TEST(DatasetsImageFolder, MissingFolder) {
  ds::ImageFolder f;
  std::string err = ds::read_image_folder(std::string(SEXTANT_TEST_OUTPUT_DIR) + "/nope", f);
  EXPECT_NE(err.find("nope/frames: not a directory"), std::string::npos) << err;
}
