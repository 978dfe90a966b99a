// LineSource limits: a compressed file that decodes to nothing is "empty file" exactly like an
// empty plain file; a line longer than kMaxLineBytes (or a file without line breaks) is an
// error naming the file and the line, read with bounded memory.
#include <bzlib.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "sextant/datasets/line_source.hpp"

namespace ds = sextant::datasets;

namespace {

std::string write_file(const std::string& name, const std::string& bytes) {
  std::filesystem::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  const std::string p = std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" + name;
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
  return p;
}

std::string gzip_of(const std::string& text) {
  z_stream z{};
  EXPECT_EQ(deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::string out(deflateBound(&z, static_cast<uLong>(text.size())) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  z.avail_in = static_cast<uInt>(text.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

std::string bzip2_of(const std::string& text) {
  std::string out(text.size() + text.size() / 100 + 600, '\0');
  auto n = static_cast<unsigned>(out.size());
  EXPECT_EQ(BZ2_bzBuffToBuffCompress(out.data(), &n, const_cast<char*>(text.data()),
                                     static_cast<unsigned>(text.size()), 9, 0, 0),
            BZ_OK);
  out.resize(n);
  return out;
}

TEST(LineSource, EmptyCompressedFilesAreEmptyFilesLikePlainOnes) {
  const std::string plain = write_file("empty.clf", "");
  const std::string gz = write_file("empty.clf.gz", gzip_of(""));
  const std::string bz = write_file("empty.clf.bz2", bzip2_of(""));
  ASSERT_GT(std::filesystem::file_size(gz), 0u);
  ASSERT_GT(std::filesystem::file_size(bz), 0u);
  for (const std::string& p : {plain, gz, bz}) {
    ds::LineSource src(p);
    EXPECT_FALSE(src.ok()) << p;
    EXPECT_EQ(src.error().to_string(), p + ": empty file");
    std::string_view line;
    EXPECT_FALSE(src.next_line(line));
  }
  // One line, compressed: delivered (the chunk read at open is not lost).
  for (const std::string& p : {write_file("one.clf.gz", gzip_of("ODOM 1\n")),
                               write_file("one.clf.bz2", bzip2_of("ODOM 1\n"))}) {
    ds::LineSource src(p);
    ASSERT_TRUE(src.ok()) << src.error().to_string();
    std::string_view line;
    ASSERT_TRUE(src.next_line(line));
    EXPECT_EQ(line, "ODOM 1");
    EXPECT_FALSE(src.next_line(line));
    EXPECT_TRUE(src.ok());
  }
}

TEST(LineSource, LineLengthIsBoundedAndTheErrorNamesFileAndLine) {
  constexpr std::size_t kMax = ds::LineSource::kMaxLineBytes;
  const std::string at_limit(kMax, 'y');
  const std::string over(kMax + 1, 'x');
  struct Case {
    std::string name, text;
    int good_lines;  // delivered before the error (-1: no error)
  };
  const Case cases[] = {{"at_limit.clf", "a\n" + at_limit + "\nb\n", -1},
                        {"over.clf", "a\nb\n" + over + "\nc\n", 2},
                        {"over_last.clf", "a\n" + over, 1},
                        {"over_last_gz.clf.gz", gzip_of("a\n" + over + "\n"), 1}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string p = write_file(c.name, c.text);
    ds::LineSource src(p);
    ASSERT_TRUE(src.ok()) << src.error().to_string();
    std::string_view line;
    int n = 0;
    while (src.next_line(line)) ++n;
    if (c.good_lines < 0) {
      EXPECT_TRUE(src.ok()) << src.error().to_string();
      EXPECT_EQ(n, 3);
    } else {
      EXPECT_EQ(n, c.good_lines);
      EXPECT_EQ(src.error().to_string(), p + ":" + std::to_string(c.good_lines + 1) +
                                             ": line longer than " + std::to_string(kMax) +
                                             " bytes");
    }
  }
}

TEST(LineSource, AFileWithoutLineBreaksEndsWithAnError) {
  ds::LineSource src("/dev/zero");
  ASSERT_TRUE(src.ok()) << src.error().to_string();
  std::string_view line;
  EXPECT_FALSE(src.next_line(line));
  EXPECT_EQ(src.error().to_string(), "/dev/zero:1: line longer than " +
                                         std::to_string(ds::LineSource::kMaxLineBytes) + " bytes");
}

}  // namespace
