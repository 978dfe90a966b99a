// Malformed CARMEN input: every case must give a message naming file and line (strict), or be
// skipped and counted (lenient), and never crash (this also runs under ASan+UBSan).
#include <bzlib.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "sextant/datasets/carmen_reader.hpp"
#include "sextant/datasets/decimal_time.hpp"

namespace ds = sextant::datasets;
namespace fs = std::filesystem;

namespace {

std::string out_path(const std::string& name) {
  fs::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  return std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" + name;
}

std::string write_file(const std::string& name, const std::string& bytes) {
  std::string p = out_path(name);
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::string flaser_line(int declared, int actual, const std::string& bad_range = "",
                        double t = 100.25) {
  std::string s = "FLASER ";
  s.append(std::to_string(declared));
  for (int i = 0; i < actual; ++i) {
    s.push_back(' ');
    if (i == 3 && !bad_range.empty()) {
      s.append(bad_range);
    } else {
      s.append("1.5");
      s.push_back(static_cast<char>('0' + i % 10));
    }
  }
  s.append(" 1.0 2.0 0.5 1.1 2.1 0.6 ");
  s.append(std::to_string(t));
  s.append(" host 0.001\n");
  return s;
}

const std::string kOdom = "ODOM 1.0 2.0 0.1 0.3 0.01 0.0 100.123456 host 0.002\n";

struct Result {
  std::size_t records = 0;
  ds::ReadError error;
  ds::ReadStats stats;
};

Result read_all(const std::string& path, ds::ReadPolicy policy = ds::ReadPolicy::kStrict) {
  ds::CarmenReader reader(path, policy);
  ds::CarmenRecord rec;
  Result r;
  while (reader.next(rec)) ++r.records;
  r.error = reader.error();
  r.stats = reader.stats();
  return r;
}

std::string gzip_bytes(const std::string& text) {
  std::string p = out_path("tmp.gz");
  gzFile g = gzopen(p.c_str(), "wb");
  gzwrite(g, text.data(), static_cast<unsigned>(text.size()));
  gzclose(g);
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::string bzip2_bytes(const std::string& text) {
  std::vector<char> out(text.size() * 2 + 1024);
  unsigned n = static_cast<unsigned>(out.size());
  EXPECT_EQ(BZ2_bzBuffToBuffCompress(out.data(), &n, const_cast<char*>(text.data()),
                                     static_cast<unsigned>(text.size()), 9, 0, 0),
            BZ_OK);
  return {out.data(), n};
}

std::string good_log(int lines) {
  std::string s = "# a comment\nPARAM robot_frontlaser_offset 0.1 100.0 host 0.0\n";
  for (int i = 0; i < lines; ++i) s += (i % 2 ? kOdom : flaser_line(180, 180));
  return s;
}

}  // namespace

TEST(DatasetsMalformed, TruncatedLineNamesFileAndLine) {
  std::string line = flaser_line(180, 180);
  std::string p =
      write_file("truncated.clf", kOdom + line.substr(0, line.size() / 2) + "\n" + kOdom);
  Result r = read_all(p);
  EXPECT_EQ(r.records, 1u);
  EXPECT_EQ(r.error.line, 2u);
  EXPECT_EQ(r.error.file, p);
  EXPECT_NE(r.error.to_string().find(p + ":2: truncated line or wrong beam count"),
            std::string::npos)
      << r.error.to_string();
}

TEST(DatasetsMalformed, WrongBeamCounts) {
  Result more = read_all(write_file("beams_more.clf", flaser_line(181, 180)));
  EXPECT_EQ(more.error.line, 1u);
  EXPECT_NE(more.error.message.find("181 beams needs 192 fields, found 191"), std::string::npos)
      << more.error.message;
  Result fewer = read_all(write_file("beams_fewer.clf", flaser_line(179, 180)));
  EXPECT_NE(fewer.error.message.find("too many fields"), std::string::npos) << fewer.error.message;
  Result negative = read_all(write_file("beams_negative.clf", "FLASER -3 1 2 3\n"));
  EXPECT_NE(negative.error.message.find("count -3 outside"), std::string::npos)
      << negative.error.message;
  Result huge = read_all(write_file("beams_huge.clf", "FLASER 99999999999 1 2 3\n"));
  EXPECT_FALSE(huge.error.empty());
}

TEST(DatasetsMalformed, NonNumericAndNaN) {
  Result word = read_all(write_file("word.clf", kOdom + flaser_line(180, 180, "1.2x")));
  EXPECT_EQ(word.error.line, 2u);
  EXPECT_NE(word.error.message.find("field 6 (range): not a number '1.2x'"), std::string::npos)
      << word.error.message;
  Result nan = read_all(write_file("nan.clf", flaser_line(180, 180, "nan")));
  EXPECT_NE(nan.error.message.find("non-finite value 'nan'"), std::string::npos)
      << nan.error.message;
  Result inf = read_all(write_file("inf.clf", "ODOM 1.0 inf 0.1 0 0 0 100.0 host 0.0\n"));
  EXPECT_NE(inf.error.message.find("field 3 (pose): non-finite"), std::string::npos)
      << inf.error.message;
  Result stamp = read_all(write_file("stamp.clf", "ODOM 1.0 1.0 0.1 0 0 0 12:30 host 0.0\n"));
  EXPECT_NE(stamp.error.message.find("field 8 (ipc_timestamp): not a number '12:30'"),
            std::string::npos)
      << stamp.error.message;
  // Exponent notation (intel-corrected writes "1.08499e-42") is accepted through the double.
  ds::CarmenReader sci(write_file("sci.clf", "ODOM 1.0 1.0 0.1 0 0 0 1.5e9 host 0.0\n"));
  ds::CarmenRecord rec;
  ASSERT_TRUE(sci.next(rec)) << sci.error().to_string();
  EXPECT_EQ(rec.odometry.stamp.utime, 1500000000000000);
}

TEST(DatasetsMalformed, BinaryGarbage) {
  std::string garbage = "FLASER 3 1.0\x01\xff 2.0\n";
  Result r = read_all(write_file("binary.clf", kOdom + garbage));
  EXPECT_EQ(r.error.line, 2u);
  EXPECT_NE(r.error.message.find("non-text byte 0x01 at column 13"), std::string::npos)
      << r.error.message;
  Result lower = read_all(write_file("lower.clf", "hello world\n"));
  EXPECT_NE(lower.error.message.find("unrecognised line (first field 'hello')"), std::string::npos)
      << lower.error.message;
}

TEST(DatasetsMalformed, EmptyAndMissingFiles) {
  Result empty = read_all(write_file("empty.clf", ""));
  EXPECT_NE(empty.error.to_string().find("empty.clf: empty file"), std::string::npos)
      << empty.error.to_string();
  Result missing = read_all(out_path("does_not_exist.clf"));
  EXPECT_NE(missing.error.to_string().find("does_not_exist.clf: cannot open: No such file"),
            std::string::npos)
      << missing.error.to_string();
}

TEST(DatasetsMalformed, CompressedStreamsMatchPlainAndTruncationIsFatal) {
  const std::string text = good_log(400);
  Result plain = read_all(write_file("good.clf", text));
  ASSERT_TRUE(plain.error.empty()) << plain.error.to_string();
  EXPECT_EQ(plain.records, 401u);
  std::string gz = gzip_bytes(text), bz = bzip2_bytes(text);
  Result rgz = read_all(write_file("good.clf.gz", gz));
  Result rbz = read_all(write_file("good.clf.bz2", bz));
  EXPECT_TRUE(rgz.error.empty()) << rgz.error.to_string();
  EXPECT_TRUE(rbz.error.empty()) << rbz.error.to_string();
  EXPECT_EQ(rgz.records, plain.records);
  EXPECT_EQ(rbz.records, plain.records);
  // Two bzip2 streams back to back (pbzip2 style) read through.
  Result rbz2 = read_all(write_file("double.clf.bz2", bz + bz));
  EXPECT_TRUE(rbz2.error.empty()) << rbz2.error.to_string();
  EXPECT_EQ(rbz2.records, 2 * plain.records);

  Result tgz = read_all(write_file("cut.clf.gz", gz.substr(0, gz.size() * 2 / 3)));
  EXPECT_NE(tgz.error.to_string().find("cut.clf.gz:"), std::string::npos);
  EXPECT_NE(tgz.error.message.find("gzip stream truncated"), std::string::npos)
      << tgz.error.to_string();
  Result tbz = read_all(write_file("cut.clf.bz2", bz.substr(0, bz.size() * 2 / 3)));
  EXPECT_NE(tbz.error.message.find("bzip2 stream"), std::string::npos) << tbz.error.to_string();
  // Even lenient reading stops on a broken stream.
  Result lbz =
      read_all(write_file("cut2.clf.bz2", bz.substr(0, bz.size() - 10)), ds::ReadPolicy::kLenient);
  EXPECT_FALSE(lbz.error.empty());
  // A corrupted byte in the middle of a gzip stream.
  std::string bad = gz;
  bad[bad.size() / 2] = static_cast<char>(bad[bad.size() / 2] ^ 0x55);
  Result cgz = read_all(write_file("corrupt.clf.gz", bad));
  EXPECT_FALSE(cgz.error.empty());
}

TEST(DatasetsMalformed, LenientSkipsAndCounts) {
  std::string text = kOdom + flaser_line(181, 180) + "garbage here\n" +
                     flaser_line(180, 180, "nan") + kOdom + "SYNC tag 1.0 host 2.0\n" + "\n" +
                     flaser_line(180, 180);
  std::string p = write_file("lenient.clf", text);
  Result strict = read_all(p);
  EXPECT_EQ(strict.records, 1u);
  EXPECT_EQ(strict.error.line, 2u);
  Result lenient = read_all(p, ds::ReadPolicy::kLenient);
  EXPECT_TRUE(lenient.error.empty());
  EXPECT_EQ(lenient.records, 3u);
  EXPECT_EQ(lenient.stats.skipped_lines, 3u);
  EXPECT_EQ(lenient.stats.unknown_lines, 1u);
  EXPECT_EQ(lenient.stats.comment_lines, 1u);
  ASSERT_EQ(lenient.stats.first_errors.size(), 3u);
  EXPECT_EQ(lenient.stats.first_errors[0].line, 2u);
  EXPECT_EQ(lenient.stats.first_errors[1].line, 3u);
  EXPECT_EQ(lenient.stats.first_errors[2].line, 4u);
}

TEST(DatasetsMalformed, CrLfAndMissingFinalNewline) {
  std::string text = "ODOM 1 2 3 4 5 6 7.5 h 0\r\nODOM 1 2 3 4 5 6 8.25 h 0";
  ds::CarmenReader reader(write_file("crlf.clf", text));
  ds::CarmenRecord rec;
  ASSERT_TRUE(reader.next(rec));
  EXPECT_EQ(rec.odometry.stamp.utime, 7500000);
  EXPECT_DOUBLE_EQ(rec.odometry.stamp.logger_timestamp, 0.0);
  ASSERT_TRUE(reader.next(rec));
  EXPECT_EQ(rec.odometry.stamp.utime, 8250000);
  EXPECT_EQ(rec.line, 2u);
  EXPECT_FALSE(reader.next(rec));
  EXPECT_TRUE(reader.error().empty()) << reader.error().to_string();
}

// Seeded mutations of a valid log: any outcome is fine except a crash or an error without
// file and line; lenient reading always gets to the end.
TEST(DatasetsMalformed, RandomMutationsNeverCrash) {
  const std::string base = good_log(40);
  std::mt19937_64 rng(20261212);
  for (int trial = 0; trial < 200; ++trial) {
    std::string text = base;
    int edits = 1 + static_cast<int>(rng() % 8);
    for (int e = 0; e < edits; ++e) {
      std::size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0:
          text[at] = static_cast<char>(rng() % 256);
          break;
        case 1:
          text.erase(at, 1 + rng() % 20);
          break;
        default:
          text.insert(at, std::string(1 + rng() % 5, static_cast<char>(rng() % 256)));
          break;
      }
      if (text.empty()) text.push_back('x');
    }
    std::string p = write_file("mutated.clf", text);
    Result strict = read_all(p);
    if (!strict.error.empty()) {
      EXPECT_GE(strict.error.line, 1u) << strict.error.to_string();
      EXPECT_EQ(strict.error.file, p);
    }
    Result lenient = read_all(p, ds::ReadPolicy::kLenient);
    EXPECT_TRUE(lenient.error.empty()) << lenient.error.to_string();
    EXPECT_EQ(lenient.records + lenient.stats.skipped_lines + lenient.stats.unknown_lines +
                  lenient.stats.comment_lines,
              lenient.stats.lines);
  }
}

TEST(DatasetsDecimalTime, ExactMicroseconds) {
  std::int64_t u = -1;
  ASSERT_TRUE(ds::seconds_text_to_utime("976052857.337284", u));
  EXPECT_EQ(u, 976052857337284);
  ASSERT_TRUE(ds::seconds_text_to_utime("1.5", u));
  EXPECT_EQ(u, 1500000);
  ASSERT_TRUE(ds::seconds_text_to_utime("0.0000005", u));  // half rounds away from zero
  EXPECT_EQ(u, 1);
  ASSERT_TRUE(ds::seconds_text_to_utime("0.0000004999", u));
  EXPECT_EQ(u, 0);
  ASSERT_TRUE(ds::seconds_text_to_utime("-0.055208", u));
  EXPECT_EQ(u, -55208);
  ASSERT_TRUE(ds::seconds_text_to_utime("12", u));
  EXPECT_EQ(u, 12000000);
  ASSERT_TRUE(ds::seconds_text_to_utime(".25", u));
  EXPECT_EQ(u, 250000);
  for (const char* bad : {"", "-", ".", "1e9", "1.2.3", "abc", "99999999999999999999"}) {
    std::int64_t v = 42;
    EXPECT_FALSE(ds::seconds_text_to_utime(bad, v)) << bad;
    EXPECT_EQ(v, 42);
  }
}
