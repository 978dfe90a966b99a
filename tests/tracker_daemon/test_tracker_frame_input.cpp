// tracker daemon input path: the allocation-free PNG decoder against OpenCV's (libpng) on the
// course frames and on synthetic images exercising every colour type and filter, malformed PNGs,
// and the image_t checks of FrameInput (encoding, size, stride, oversize, JPEG header).
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/tracker/frame_input.hpp"

namespace st = sextant::tracker;

namespace {
const std::string kFrames = std::string(SEXTANT_SHARED_DATA_DIR) + "/course/w2/training6/frames";

std::vector<std::uint8_t> read_file(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// OpenCV's decode of the same bytes, as packed RGB (the oracle).
cv::Mat opencv_rgb(const std::vector<std::uint8_t>& png) {
  const cv::Mat bgr = cv::imdecode(png, cv::IMREAD_COLOR);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

void expect_same_as_opencv(st::PngDecoder& dec, const std::vector<std::uint8_t>& png,
                           const std::string& what) {
  std::vector<std::uint8_t> out(3 * 640 * 480, 0);
  int w = 0, h = 0;
  ASSERT_EQ(dec.decode(png.data(), png.size(), out.data(), w, h), st::PngStatus::kOk) << what;
  const cv::Mat ref = opencv_rgb(png);
  ASSERT_EQ(w, ref.cols) << what;
  ASSERT_EQ(h, ref.rows) << what;
  ASSERT_TRUE(ref.isContinuous());
  EXPECT_EQ(std::memcmp(out.data(), ref.data, static_cast<std::size_t>(3 * w * h)), 0) << what;
}

// Filter type bytes (ISO 15948 section 9) of a non-interlaced 8-bit PNG, by inflating its IDAT
// with zlib directly: proves which reconstruction paths a test image exercised.
std::set<int> filter_types(const std::vector<std::uint8_t>& png, int width, int height,
                           int channels) {
  std::vector<std::uint8_t> idat;
  for (std::size_t pos = 8; pos + 12 <= png.size();) {
    const std::size_t len = (std::size_t{png[pos]} << 24) | (std::size_t{png[pos + 1]} << 16) |
                            (std::size_t{png[pos + 2]} << 8) | png[pos + 3];
    if (std::memcmp(&png[pos + 4], "IDAT", 4) == 0)
      idat.insert(idat.end(), &png[pos + 8], &png[pos + 8] + len);
    pos += 12 + len;
  }
  const std::size_t row = 1 + static_cast<std::size_t>(width) * channels;
  std::vector<std::uint8_t> raw(row * height);
  uLongf n = raw.size();
  std::set<int> types;
  if (uncompress(raw.data(), &n, idat.data(), idat.size()) != Z_OK) return types;
  for (int y = 0; y < height; ++y) types.insert(raw[y * row]);
  return types;
}

// A minimal PNG encoder for the test: row y uses filter (y % 5) (ISO 15948 section 9.2 forward
// filters), so every reconstruction path of the decoder runs; compressed by zlib's compress().
void put_chunk(std::vector<std::uint8_t>& out, const char* type,
               const std::vector<std::uint8_t>& body) {
  const auto n = static_cast<std::uint32_t>(body.size());
  for (int s : {24, 16, 8, 0}) out.push_back(static_cast<std::uint8_t>(n >> s));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), body.begin(), body.end());
  const uLong crc = crc32(0L, out.data() + start, static_cast<uInt>(body.size() + 4));
  for (int s : {24, 16, 8, 0}) out.push_back(static_cast<std::uint8_t>(crc >> s));
}

std::vector<std::uint8_t> encode_png_all_filters(const cv::Mat& img, int color_type) {
  const int w = img.cols, h = img.rows, ch = img.channels();
  const std::size_t rb = static_cast<std::size_t>(w) * ch;
  std::vector<std::uint8_t> raw;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* x = img.ptr<std::uint8_t>(y);
    const std::uint8_t* up = y > 0 ? img.ptr<std::uint8_t>(y - 1) : nullptr;
    const int f = y % 5;
    raw.push_back(static_cast<std::uint8_t>(f));
    for (std::size_t i = 0; i < rb; ++i) {
      const int a = i >= static_cast<std::size_t>(ch) ? x[i - ch] : 0, b = up ? up[i] : 0,
                c = (up && i >= static_cast<std::size_t>(ch)) ? up[i - ch] : 0;
      int pred = 0;
      if (f == 1) pred = a;
      if (f == 2) pred = b;
      if (f == 3) pred = (a + b) / 2;
      if (f == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
      }
      raw.push_back(static_cast<std::uint8_t>(x[i] - pred));
    }
  }
  std::vector<std::uint8_t> z(compressBound(raw.size()));
  uLongf zn = z.size();
  if (compress(z.data(), &zn, raw.data(), raw.size()) != Z_OK) return {};
  z.resize(zn);
  std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  for (std::uint32_t v : {static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h)})
    for (int s : {24, 16, 8, 0}) ihdr.push_back(static_cast<std::uint8_t>(v >> s));
  ihdr.insert(ihdr.end(), {8, static_cast<std::uint8_t>(color_type), 0, 0, 0});
  put_chunk(png, "IHDR", ihdr);
  // Split the stream over two IDAT chunks: chunk boundaries must not matter.
  const std::size_t half = z.size() / 2;
  put_chunk(png, "IDAT",
            std::vector<std::uint8_t>(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(half)));
  put_chunk(png, "IDAT",
            std::vector<std::uint8_t>(z.begin() + static_cast<std::ptrdiff_t>(half), z.end()));
  put_chunk(png, "IEND", {});
  return png;
}

sextant::image_t raw_image(int w, int h, int stride, std::int8_t enc) {
  sextant::image_t m{};
  m.utime = 1;
  m.width = w;
  m.height = h;
  m.row_stride = stride;
  m.encoding = enc;
  m.size = stride * h;
  m.data.assign(static_cast<std::size_t>(m.size), 7);
  return m;
}
}  // namespace

TEST(TrackerPngDecoder, CourseFramesEqualOpenCvAndDecodeWithoutAllocating) {
  if (!std::filesystem::exists(kFrames)) GTEST_SKIP() << "missing " << kFrames;
  st::PngDecoder dec(640, 480);
  std::vector<std::uint8_t> out(3 * 640 * 480);
  int frames = 0;
  for (const auto& e : std::filesystem::directory_iterator(kFrames)) {
    const auto png = read_file(e.path().string());
    expect_same_as_opencv(dec, png, e.path().string());
    // Decoding again (the zlib window exists now) must not touch the heap.
    sextant::AllocationScope scope;
    int w = 0, h = 0;
    ASSERT_EQ(dec.decode(png.data(), png.size(), out.data(), w, h), st::PngStatus::kOk);
    EXPECT_EQ(scope.count(), 0u) << e.path();
    ++frames;
  }
  EXPECT_EQ(frames, 91);
}

TEST(TrackerPngDecoder, EveryColourTypeAndFilterAgreesWithOpenCv) {
  // Smooth gradients plus seeded noise make libpng's adaptive filter choice use all five filters.
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> noise(0, 40);
  cv::Mat rgba(37, 53, CV_8UC4);
  for (int y = 0; y < rgba.rows; ++y)
    for (int x = 0; x < rgba.cols; ++x)
      rgba.at<cv::Vec4b>(y, x) =
          cv::Vec4b(static_cast<std::uint8_t>(4 * x + noise(rng)), static_cast<std::uint8_t>(5 * y),
                    static_cast<std::uint8_t>((x * y) % 256), static_cast<std::uint8_t>(200 + y));
  cv::Mat bgr, grey;
  cv::cvtColor(rgba, bgr, cv::COLOR_BGRA2BGR);
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  st::PngDecoder dec(640, 480);
  std::set<int> used;
  for (int strategy : {cv::IMWRITE_PNG_STRATEGY_DEFAULT, cv::IMWRITE_PNG_STRATEGY_FILTERED,
                       cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY, cv::IMWRITE_PNG_STRATEGY_RLE}) {
    for (int level : {0, 1, 9}) {
      for (const cv::Mat* img : {&bgr, &rgba, &grey}) {
        std::vector<std::uint8_t> png;
        ASSERT_TRUE(
            cv::imencode(".png", *img, png,
                         {cv::IMWRITE_PNG_COMPRESSION, level, cv::IMWRITE_PNG_STRATEGY, strategy}));
        for (int f : filter_types(png, img->cols, img->rows, img->channels())) used.insert(f);
        expect_same_as_opencv(dec, png,
                              "channels " + std::to_string(img->channels()) + " strategy " +
                                  std::to_string(strategy) + " level " + std::to_string(level));
      }
    }
  }
  // OpenCV's libpng picks filters adaptively (here not all five): the test encoder forces each.
  for (int color_type : {0, 2, 6}) {
    cv::Mat src;  // channel order as stored in the PNG
    if (color_type == 0) src = grey;
    if (color_type == 2) cv::cvtColor(bgr, src, cv::COLOR_BGR2RGB);
    if (color_type == 6) cv::cvtColor(rgba, src, cv::COLOR_BGRA2RGBA);
    const auto png = encode_png_all_filters(src, color_type);
    for (int f : filter_types(png, src.cols, src.rows, src.channels())) used.insert(f);
    expect_same_as_opencv(dec, png, "forced filters, colour type " + std::to_string(color_type));
  }
  EXPECT_EQ(used, (std::set<int>{0, 1, 2, 3, 4})) << "the images did not exercise every PNG filter";
}

TEST(TrackerPngDecoder, MalformedAndUnsupportedFilesAreRejected) {
  cv::Mat img(20, 30, CV_8UC3, cv::Scalar(10, 200, 30));
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", img, png));
  std::vector<std::uint8_t> out(3 * 640 * 480);
  int w = 0, h = 0;
  st::PngDecoder dec(640, 480);
  ASSERT_EQ(dec.decode(png.data(), png.size(), out.data(), w, h), st::PngStatus::kOk);
  // Truncated at every length: never ok, never a crash (ASan checks the reads).
  for (std::size_t n = 0; n < png.size(); ++n)
    ASSERT_NE(dec.decode(png.data(), n, out.data(), w, h), st::PngStatus::kOk) << n;
  // One flipped bit anywhere after the signature breaks a CRC (or the signature itself).
  for (std::size_t i = 0; i < png.size(); i += 7) {
    auto bad = png;
    bad[i] ^= 0x10;
    EXPECT_NE(dec.decode(bad.data(), bad.size(), out.data(), w, h), st::PngStatus::kOk) << i;
  }
  EXPECT_EQ(dec.decode(nullptr, 0, out.data(), w, h), st::PngStatus::kNotPng);
  // 16-bit depth and palettes are reported as unsupported.
  cv::Mat deep(8, 8, CV_16UC3, cv::Scalar(1000, 2000, 3000));
  std::vector<std::uint8_t> png16;
  ASSERT_TRUE(cv::imencode(".png", deep, png16));
  EXPECT_EQ(dec.decode(png16.data(), png16.size(), out.data(), w, h), st::PngStatus::kUnsupported);
  // Larger than the decoder's maximum: rejected from the header, before inflating.
  st::PngDecoder small(29, 20);
  EXPECT_EQ(small.decode(png.data(), png.size(), out.data(), w, h), st::PngStatus::kTooLarge);
  // Still works after all that.
  ASSERT_EQ(dec.decode(png.data(), png.size(), out.data(), w, h), st::PngStatus::kOk);
  EXPECT_EQ(w, 30);
  EXPECT_EQ(h, 20);
  EXPECT_EQ(out[0], 30);  // R of BGR (10, 200, 30)
  EXPECT_EQ(out[2], 10);
}

TEST(TrackerFrameInput, RawImagesAreCheckedAndUsedInPlace) {
  st::FrameInput in(160, 120);
  sextant::ball_detector::ImageView v;
  auto ok = raw_image(160, 120, 480, sextant::image_t::ENCODING_RGB8);
  ASSERT_EQ(in.convert(ok, v), st::FrameStatus::kOk);
  EXPECT_EQ(v.data, reinterpret_cast<const std::uint8_t*>(ok.data.data()));  // no copy
  EXPECT_EQ(v.order, sextant::ball_detector::PixelOrder::kRgb);
  auto bgr = raw_image(100, 50, 304, sextant::image_t::ENCODING_BGR8);  // padded rows
  ASSERT_EQ(in.convert(bgr, v), st::FrameStatus::kOk);
  EXPECT_EQ(v.row_stride, 304);
  EXPECT_EQ(v.order, sextant::ball_detector::PixelOrder::kBgr);

  auto mono = raw_image(160, 120, 160, sextant::image_t::ENCODING_MONO8);
  EXPECT_EQ(in.convert(mono, v), st::FrameStatus::kBadEncoding);
  auto unknown = ok;
  unknown.encoding = 42;
  EXPECT_EQ(in.convert(unknown, v), st::FrameStatus::kBadEncoding);
  auto short_data = ok;
  short_data.data.resize(short_data.data.size() - 1);
  short_data.size -= 1;
  EXPECT_EQ(in.convert(short_data, v), st::FrameStatus::kBadSize);  // size != row_stride * height
  auto narrow = raw_image(160, 120, 479, sextant::image_t::ENCODING_RGB8);
  EXPECT_EQ(in.convert(narrow, v), st::FrameStatus::kBadSize);  // stride < 3 * width
  auto big = raw_image(161, 120, 483, sextant::image_t::ENCODING_RGB8);
  EXPECT_EQ(in.convert(big, v), st::FrameStatus::kTooLarge);
  auto empty = raw_image(0, 120, 0, sextant::image_t::ENCODING_RGB8);
  EXPECT_EQ(in.convert(empty, v), st::FrameStatus::kBadSize);
}

TEST(TrackerFrameInput, CompressedImagesDecodeAndHeadersAreChecked) {
  cv::Mat bgr(40, 60, CV_8UC3);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 60; ++x)
      bgr.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<std::uint8_t>(4 * x), 90, static_cast<std::uint8_t>(6 * y));
  st::FrameInput in(64, 48);
  sextant::ball_detector::ImageView v;
  for (const char* ext : {".png", ".jpg"}) {
    std::vector<std::uint8_t> bytes;
    ASSERT_TRUE(cv::imencode(ext, bgr, bytes));
    sextant::image_t m{};
    m.encoding = std::string(ext) == ".png" ? sextant::image_t::ENCODING_PNG
                                            : sextant::image_t::ENCODING_JPEG;
    m.width = 60;
    m.height = 40;
    m.size = static_cast<std::int32_t>(bytes.size());
    m.data.assign(bytes.begin(), bytes.end());
    ASSERT_EQ(in.convert(m, v), st::FrameStatus::kOk) << ext;
    EXPECT_EQ(v.width, 60);
    EXPECT_EQ(v.height, 40);
    // Pixel (30, 20) in the source is B = 120, G = 90, R = 120 (JPEG: lossy, within 8).
    const std::uint8_t* px = v.data + 20 * v.row_stride + 3 * 30;
    const int r = v.order == sextant::ball_detector::PixelOrder::kRgb ? px[0] : px[2];
    EXPECT_NEAR(r, 120, 8) << ext;
    EXPECT_NEAR(px[1], 90, 8) << ext;
    if (m.encoding == sextant::image_t::ENCODING_JPEG) {
      int w = 0, h = 0;
      ASSERT_TRUE(st::jpeg_size(bytes.data(), bytes.size(), w, h));
      EXPECT_EQ(w, 60);
      EXPECT_EQ(h, 40);
      for (std::size_t k = 0; k < bytes.size(); k += 13)
        (void)st::jpeg_size(bytes.data(), k, w, h);  // no overread
    }
    auto lie = m;
    lie.width = 61;  // header disagrees with the file
    EXPECT_EQ(in.convert(lie, v), st::FrameStatus::kBadSize) << ext;
    auto garbage = m;
    for (std::size_t k = 0; k < garbage.data.size(); k += 3)
      garbage.data[k] = static_cast<std::uint8_t>(k);
    EXPECT_NE(in.convert(garbage, v), st::FrameStatus::kOk) << ext;
  }
  // Oversize compressed images are rejected from the header.
  cv::Mat large(49, 60, CV_8UC3, cv::Scalar(1, 2, 3));
  for (const char* ext : {".png", ".jpg"}) {
    std::vector<std::uint8_t> bytes;
    ASSERT_TRUE(cv::imencode(ext, large, bytes));
    sextant::image_t m{};
    m.encoding = std::string(ext) == ".png" ? sextant::image_t::ENCODING_PNG
                                            : sextant::image_t::ENCODING_JPEG;
    m.size = static_cast<std::int32_t>(bytes.size());
    m.data.assign(bytes.begin(), bytes.end());
    EXPECT_EQ(in.convert(m, v), st::FrameStatus::kTooLarge) << ext;
  }
}
