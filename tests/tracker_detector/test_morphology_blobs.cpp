// Binary morphology and connected components against brute-force oracles on random masks.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <vector>

#include "sextant/ball_detector/binary_morphology.hpp"
#include "sextant/ball_detector/blob_extractor.hpp"

namespace sb = sextant::ball_detector;

namespace {

std::vector<std::uint8_t> random_mask(int w, int h, double p, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution b(p);
  std::vector<std::uint8_t> m(w * h);
  for (auto& v : m) v = b(rng) ? 1 : 0;
  return m;
}

TEST(TrackerMorphology, MatchesBruteForceSquareWindow) {
  const int w = 37, h = 23;
  for (int r : {1, 2, 3}) {
    for (bool erode : {true, false}) {
      auto m = random_mask(w, h, erode ? 0.8 : 0.1, 10 + r);
      std::vector<std::uint8_t> ref(w * h);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          int v = erode ? 1 : 0;
          for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx) {
              const int xx = x + dx, yy = y + dy;
              if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
              v = erode ? std::min<int>(v, m[yy * w + xx]) : std::max<int>(v, m[yy * w + xx]);
            }
          ref[y * w + x] = static_cast<std::uint8_t>(v);
        }
      std::vector<std::uint8_t> scratch(w * h);
      if (erode) {
        sb::erode_square(m.data(), scratch.data(), w, h, r);
      } else {
        sb::dilate_square(m.data(), scratch.data(), w, h, r);
      }
      EXPECT_EQ(m, ref) << "r " << r << " erode " << erode;
    }
  }
}

// Oracle labelling: repeated min-label propagation over 8-neighbours until nothing changes.
std::vector<int> oracle_areas(const std::vector<std::uint8_t>& m, int w, int h) {
  std::vector<int> label(w * h, -1);
  for (int i = 0; i < w * h; ++i)
    if (m[i]) label[i] = i;
  bool changed = true;
  while (changed) {
    changed = false;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if (label[y * w + x] < 0) continue;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= w || yy >= h || label[yy * w + xx] < 0) continue;
            if (label[yy * w + xx] < label[y * w + x]) {
              label[y * w + x] = label[yy * w + xx];
              changed = true;
            }
          }
      }
  }
  std::map<int, int> area;
  for (int l : label)
    if (l >= 0) ++area[l];
  std::vector<int> out;
  for (const auto& [l, a] : area) out.push_back(a);
  std::sort(out.rbegin(), out.rend());
  return out;
}

TEST(TrackerBlobs, AreasAndCountMatchOracleLabelling) {
  const int w = 41, h = 29;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    auto m = random_mask(w, h, 0.35, seed);
    const auto ref = oracle_areas(m, w, h);
    sb::BlobExtractor ex(w * h);
    std::vector<sb::Detection> out(ref.size() + 3);
    const int n = ex.extract(m.data(), w, h, 1, out, [](int, int) { return 1.0; });
    ASSERT_EQ(n, static_cast<int>(ref.size()));
    EXPECT_EQ(ex.blobs_seen(), n);
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(out[i].area, ref[i]);
      EXPECT_EQ(out[i].score, 1.0);
    }
    // bounded output keeps the 3 largest
    auto m2 = random_mask(w, h, 0.35, seed);
    std::vector<sb::Detection> top(3);
    ASSERT_EQ(ex.extract(m2.data(), w, h, 1, top, [](int, int) { return 0.0; }),
              std::min<int>(3, ref.size()));
    for (int i = 0; i < std::min<int>(3, ref.size()); ++i) EXPECT_EQ(top[i].area, ref[i]);
  }
}

TEST(TrackerBlobs, CentroidOfASquareIsItsCentre) {
  const int w = 20, h = 10;
  std::vector<std::uint8_t> m(w * h, 0);
  for (int y = 2; y < 6; ++y)
    for (int x = 5; x < 9; ++x) m[y * w + x] = 1;
  sb::BlobExtractor ex(w * h);
  std::vector<sb::Detection> out(1);
  ASSERT_EQ(ex.extract(m.data(), w, h, 1, out, [](int, int) { return 0.0; }), 1);
  EXPECT_DOUBLE_EQ(out[0].u, 7.0);  // pixels 5..8 cover [5, 9)
  EXPECT_DOUBLE_EQ(out[0].v, 4.0);
  EXPECT_EQ(out[0].min_x, 5);
  EXPECT_EQ(out[0].max_y, 5);
}

}  // namespace
