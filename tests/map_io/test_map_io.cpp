#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "sextant/io/atomic_file.hpp"
#include "sextant/io/grid_map.hpp"
#include "sextant/io/map_crop.hpp"
#include "sextant/io/pgm.hpp"
#include "sextant/io/png_render.hpp"
#include "sextant/io/ros_map.hpp"

// The largest single operator new request since the last reset: a parser must not allocate
// for a raster its bytes cannot hold (replaces the global operator new of this test binary).
namespace {
std::atomic<std::size_t> g_largest_new{0};
void* counted_new(std::size_t n) {
  std::size_t prev = g_largest_new.load(std::memory_order_relaxed);
  while (n > prev && !g_largest_new.compare_exchange_weak(prev, n, std::memory_order_relaxed)) {
  }
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
}  // namespace
void* operator new(std::size_t n) { return counted_new(n); }
void* operator new[](std::size_t n) { return counted_new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace fs = std::filesystem;
using namespace sextant::map_io;

namespace {

fs::path out_dir(const std::string& name) {
  fs::path d = fs::path(SEXTANT_TEST_OUTPUT_DIR) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_text(const fs::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary);
  f << s;
}

GridMap random_map(int w, int h, std::uint64_t seed, bool trinary_only) {
  std::mt19937_64 rng(seed);
  GridMap m;
  m.resolution = 0.05;
  m.origin_x = -12.345;
  m.origin_y = 7.5;
  m.origin_yaw = 0.1;
  m.resize(w, h);
  std::uniform_int_distribution<int> pick(0, 2), val(-1, 100);
  for (auto& c : m.cells) {
    if (trinary_only) {
      const int k = pick(rng);
      c = static_cast<std::int8_t>(k == 0 ? -1 : (k == 1 ? 0 : 100));
    } else {
      c = static_cast<std::int8_t>(val(rng));
    }
  }
  return m;
}

const char* kYamlTail =
    "resolution: 0.1\norigin: [1.0, -2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: "
    "0.196\n";

TEST(MapIo, TrinaryRoundTripIsExact) {
  const fs::path d = out_dir("trinary");
  GridMap m = random_map(37, 23, 1, true);
  ASSERT_EQ(write_ros_map(d / "map.yaml", m), "");
  EXPECT_TRUE(fs::exists(d / "map.pgm"));
  GridMap back;
  RosMapMetadata meta;
  ASSERT_EQ(read_ros_map(d / "map.yaml", back, &meta), "");
  EXPECT_EQ(meta.image, "map.pgm");
  EXPECT_EQ(back.width, m.width);
  EXPECT_EQ(back.height, m.height);
  EXPECT_EQ(back.resolution, m.resolution);  // shortest round-trip formatting: bit exact
  EXPECT_EQ(back.origin_x, m.origin_x);
  EXPECT_EQ(back.origin_y, m.origin_y);
  EXPECT_EQ(back.origin_yaw, m.origin_yaw);
  EXPECT_EQ(back.cells, m.cells);
}

TEST(MapIo, ImageNamesYamlWouldMisreadAreQuoted) {
  const fs::path d = out_dir("quoted");
  GridMap m = random_map(5, 4, 3, true);
  RosMapWriteOptions opt;
  opt.image_name = "my map #1.pgm";
  ASSERT_EQ(write_ros_map(d / "q.yaml", m, opt), "");
  EXPECT_TRUE(fs::exists(d / "my map #1.pgm"));
  GridMap back;
  RosMapMetadata meta;
  ASSERT_EQ(read_ros_map(d / "q.yaml", back, &meta), "");
  EXPECT_EQ(meta.image, "my map #1.pgm");
  EXPECT_EQ(back.cells, m.cells);
}

TEST(MapIo, RawRoundTripIsLossless) {
  const fs::path d = out_dir("raw");
  GridMap m = random_map(50, 41, 2, false);
  RosMapWriteOptions opt;
  opt.mode = PixelMode::kRaw;
  ASSERT_EQ(write_ros_map(d / "raw.yaml", m, opt), "");
  GridMap back;
  RosMapMetadata meta;
  ASSERT_EQ(read_ros_map(d / "raw.yaml", back, &meta), "");
  EXPECT_EQ(meta.mode, PixelMode::kRaw);
  EXPECT_EQ(back.cells, m.cells);
}

TEST(MapIo, TrinaryWriteUsesMapSaverThresholds) {
  const fs::path d = out_dir("saver");
  GridMap m;
  m.resize(8, 1);
  const std::int8_t in[8] = {-1, 0, 25, 26, 50, 64, 65, 100};
  const std::int8_t want[8] = {-1, 0, 0, -1, -1, -1, 100, 100};  // free <= 25, occupied >= 65
  for (int i = 0; i < 8; ++i) m.at(i, 0) = in[i];
  ASSERT_EQ(write_ros_map(d / "m.yaml", m), "");
  GrayImage img;
  ASSERT_EQ(read_pgm(d / "m.pgm", img), "");
  const std::uint8_t want_px[8] = {205, 254, 254, 205, 205, 205, 0, 0};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(img.pixels[static_cast<std::size_t>(i)], want_px[i]) << i;
  GridMap back;
  ASSERT_EQ(read_ros_map(d / "m.yaml", back), "");
  for (int i = 0; i < 8; ++i) EXPECT_EQ(back.at(i, 0), want[i]) << i;
}

// map_server trinary rule with occupied 0.65 / free 0.196, solved by hand in integers:
// occupied iff (255-c)/255 > 0.65 iff c <= 89; free iff (255-c)/255 < 0.196 iff c >= 206.
TEST(MapIo, PixelRuleMatchesMapServerForAllBytes) {
  RosMapMetadata meta;
  for (int c = 0; c < 256; ++c) {
    const std::int8_t want = c <= 89 ? 100 : (c >= 206 ? 0 : -1);
    EXPECT_EQ(pixel_to_cell(static_cast<std::uint8_t>(c), meta), want) << "pixel " << c;
  }
  meta.negate = true;  // whiter is occupied
  for (int c = 0; c < 256; ++c) {
    const std::int8_t want = c >= 166 ? 100 : (c <= 49 ? 0 : -1);
    EXPECT_EQ(pixel_to_cell(static_cast<std::uint8_t>(c), meta), want) << "negated pixel " << c;
  }
}

TEST(MapIo, ScaleModeIsMonotoneBetweenThresholds) {
  RosMapMetadata meta;
  meta.mode = PixelMode::kScale;
  meta.occupied_thresh = 0.9;
  meta.free_thresh = 0.1;
  int prev = 101;
  for (int c = 0; c < 256; ++c) {
    const int v = pixel_to_cell(static_cast<std::uint8_t>(c), meta);
    const double p = (255.0 - c) / 255.0;
    if (p > 0.9)
      EXPECT_EQ(v, 100);
    else if (p < 0.1)
      EXPECT_EQ(v, 0);
    else {
      EXPECT_GE(v, 1);
      EXPECT_LE(v, 99);
      EXPECT_NEAR(v, 1 + 98 * (p - 0.1) / 0.8, 1.0);
    }
    EXPECT_LE(v, prev);  // darker = more occupied
    prev = v;
  }
}

TEST(MapIo, ImageTopRowIsHighestY) {
  const fs::path d = out_dir("flip");
  // 3x2 image: top row black (occupied), bottom row white (free).
  std::string pgm = "P5\n3 2\n255\n";
  pgm += std::string(3, '\0');
  pgm += std::string(3, '\xfe');
  write_text(d / "f.pgm", pgm);
  write_text(d / "f.yaml", std::string("image: f.pgm\n") + kYamlTail);
  GridMap m;
  ASSERT_EQ(read_ros_map(d / "f.yaml", m), "");
  ASSERT_EQ(m.width, 3);
  ASSERT_EQ(m.height, 2);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(m.at(c, 1), 100);  // row 1 = top
    EXPECT_EQ(m.at(c, 0), 0);
  }
  EXPECT_DOUBLE_EQ(m.origin_x, 1.0);
  EXPECT_DOUBLE_EQ(m.origin_y, -2.0);
  EXPECT_DOUBLE_EQ(m.resolution, 0.1);
}

TEST(MapIo, NegateSwapsFreeAndOccupied) {
  const fs::path d = out_dir("negate");
  std::string pgm = "P5\n2 1\n255\n";
  pgm += '\0';
  pgm += '\xff';
  write_text(d / "n.pgm", pgm);
  write_text(d / "n.yaml", "image: n.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 1\n");
  GridMap m;
  ASSERT_EQ(read_ros_map(d / "n.yaml", m), "");
  EXPECT_EQ(m.at(0, 0), 0);    // black is free when negated
  EXPECT_EQ(m.at(1, 0), 100);  // white is occupied
}

TEST(MapIo, ReadsAsciiP2WithCommentsAnd16BitP5) {
  GrayImage img;
  ASSERT_EQ(parse_pgm("P2\n# a comment\n3 1 # inline\n10\n0 5\n10\n", "a.pgm", img), "");
  ASSERT_EQ(img.pixels.size(), 3u);
  EXPECT_EQ(img.pixels[0], 0);
  EXPECT_EQ(img.pixels[1], 128);  // round(5 * 255 / 10)
  EXPECT_EQ(img.pixels[2], 255);
  std::string p16 = "P5 2 1 65535\n";
  p16 += "\xff\xff";
  p16 += std::string("\x80\x00", 2);
  ASSERT_EQ(parse_pgm(p16, "b.pgm", img), "");
  EXPECT_EQ(img.pixels[0], 255);
  EXPECT_EQ(img.pixels[1], 128);  // round(32768 * 255 / 65535)
}

TEST(MapIo, MalformedPgmErrorsNameFileAndProblem) {
  GrayImage img;
  std::string bad = "P5\n100 50\n255\n" + std::string(4000, 'x');
  EXPECT_EQ(parse_pgm(bad, "map.pgm", img),
            "map.pgm: header says 100x50 (5000 bytes) but holds 4000 bytes");
  EXPECT_NE(parse_pgm("P6\n1 1\n255\n\n", "c.pgm", img).find("c.pgm: not a PGM"),
            std::string::npos);
  EXPECT_NE(parse_pgm("P5\nabc 1\n255\n", "d.pgm", img).find("width missing"), std::string::npos);
  EXPECT_NE(parse_pgm("P5\n2 2\n", "e.pgm", img).find("maxval missing"), std::string::npos);
  EXPECT_NE(parse_pgm("P5\n0 2\n255\n", "f.pgm", img).find("is empty"), std::string::npos);
  EXPECT_NE(parse_pgm("P5\n2 2\n70000\n", "g.pgm", img).find("maxval 70000"), std::string::npos);
  EXPECT_NE(parse_pgm("P5\n99999 99999\n255\n", "h.pgm", img).find("exceeds the limit"),
            std::string::npos);
  // 2^32 x 2^32 pixels: the product wraps to 0 in 64 bits; each side is checked first.
  EXPECT_NE(parse_pgm("P5\n4294967296 4294967296\n255\n", "o.pgm", img).find("exceeds the limit"),
            std::string::npos);
  EXPECT_EQ(parse_pgm("P2\n2 2\n255\n1 2 3\n", "i.pgm", img),
            "i.pgm: header says 2x2 but holds 3 values");
  EXPECT_NE(parse_pgm("P2\n2 1\n255\n1\nzz\n", "j.pgm", img)
                .find("j.pgm: line 5: pixel 1 is not a number"),
            std::string::npos);
  EXPECT_NE(parse_pgm("P2\n1 1\n7\n9\n", "k.pgm", img).find("exceeds maxval 7"), std::string::npos);
  EXPECT_NE(parse_pgm("P2\n1 1\n7\n1 2\n", "l.pgm", img).find("more values follow"),
            std::string::npos);
  EXPECT_NE(parse_pgm("", "m.pgm", img).find("not a PGM"), std::string::npos);
  EXPECT_NE(read_pgm(fs::path(SEXTANT_TEST_OUTPUT_DIR) / "absent.pgm", img)
                .find("absent.pgm: no such file"),
            std::string::npos);
}

TEST(MapIo, MalformedYamlErrorsNameFileAndField) {
  RosMapMetadata meta;
  EXPECT_EQ(parse_ros_map_yaml("resolution: 0.1\norigin: [0,0,0]\n", "map.yaml", meta),
            "map.yaml: field 'image' missing");
  EXPECT_EQ(parse_ros_map_yaml("image: a.pgm\norigin: [0,0,0]\n", "map.yaml", meta),
            "map.yaml: field 'resolution' missing");
  EXPECT_EQ(parse_ros_map_yaml("image: a.pgm\nresolution: 0.1\n", "map.yaml", meta),
            "map.yaml: field 'origin' missing");
  EXPECT_EQ(
      parse_ros_map_yaml("image: a.pgm\nresolution: abc\norigin: [0,0,0]\n", "map.yaml", meta),
      "map.yaml:2: field 'resolution': expected a positive number, got 'abc'");
  EXPECT_EQ(parse_ros_map_yaml("image: a.pgm\nresolution: -1\norigin: [0,0,0]\n", "map.yaml", meta),
            "map.yaml:2: field 'resolution': expected a positive number, got '-1'");
  // Finite but absurd values are refused naming the field.
  EXPECT_EQ(
      parse_ros_map_yaml("image: a.pgm\nresolution: 5e-324\norigin: [0,0,0]\n", "map.yaml", meta),
      "map.yaml:2: field 'resolution': '5e-324' is outside [1e-06, 1000] m per cell");
  EXPECT_EQ(
      parse_ros_map_yaml("image: a.pgm\nresolution: 2000\norigin: [0,0,0]\n", "map.yaml", meta),
      "map.yaml:2: field 'resolution': '2000' is outside [1e-06, 1000] m per cell");
  EXPECT_EQ(parse_ros_map_yaml("image: a.pgm\nresolution: 0.05\norigin: [1e308, 0, 0]\n",
                               "map.yaml", meta),
            "map.yaml:3: field 'origin': element 0 '1e308' is outside [-1e+08, 1e+08] m");
  EXPECT_EQ(parse_ros_map_yaml("image: a.pgm\nresolution: 0.05\norigin: [0, -1e9, 0]\n", "map.yaml",
                               meta),
            "map.yaml:3: field 'origin': element 1 '-1e9' is outside [-1e+08, 1e+08] m");
  EXPECT_EQ(parse_ros_map_yaml("image: a.pgm\nresolution: 0.05\norigin: [0, 0, 1e300]\n",
                               "map.yaml", meta),
            "map.yaml:3: field 'origin': element 2 '1e300' is outside [-100, 100] rad");
  EXPECT_EQ(
      parse_ros_map_yaml("image: a.pgm\nresolution: 0.05\norigin: [-5000000.5, 9999999, 3.14]\n",
                         "map.yaml", meta),
      "");
  EXPECT_EQ(parse_ros_map_yaml("image: a.pgm\nresolution: 1\norigin: [0, 0]\n", "map.yaml", meta),
            "map.yaml:3: field 'origin': expected 3 elements [x, y, yaw], got 2");
  EXPECT_EQ(
      parse_ros_map_yaml("image: a.pgm\nresolution: 1\norigin: [0, x, 0]\n", "map.yaml", meta),
      "map.yaml:3: field 'origin': element 1 'x' is not a number");
  EXPECT_EQ(parse_ros_map_yaml("image: a.pgm\nresolution: 1\norigin: 0 0 0\n", "map.yaml", meta),
            "map.yaml:3: field 'origin': expected [x, y, yaw], got '0 0 0'");
  EXPECT_EQ(parse_ros_map_yaml("image: a.pgm\nresolution: 1\norigin: [0,0,0]\nnegate: 2\n",
                               "map.yaml", meta),
            "map.yaml:4: field 'negate': expected 0 or 1, got '2'");
  EXPECT_EQ(parse_ros_map_yaml("image: a.pgm\nresolution: 1\norigin: [0,0,0]\nfree_thresh: 1.5\n",
                               "m.yaml", meta),
            "m.yaml:4: field 'free_thresh': expected a number in [0, 1], got '1.5'");
  EXPECT_EQ(parse_ros_map_yaml("image: a.pgm\nresolution: 1\norigin: [0,0,0]\nmode: fancy\n",
                               "m.yaml", meta),
            "m.yaml:4: field 'mode': expected trinary, scale or raw, got 'fancy'");
  EXPECT_EQ(parse_ros_map_yaml("image: a.pgm\nresolution: 1\nresolution: 2\norigin: [0,0,0]\n",
                               "m.yaml", meta),
            "m.yaml:3: field 'resolution' repeated (first on line 2)");
  EXPECT_EQ(parse_ros_map_yaml("image: a.pgm\nnonsense line\n", "m.yaml", meta),
            "m.yaml:2: expected 'key: value', got 'nonsense line'");
  EXPECT_NE(parse_ros_map_yaml("image: a.pgm\nresolution: 1\norigin: [0,0,0]\nfree_thresh: 0.7\n",
                               "m.yaml", meta)
                .find("exceeds 'occupied_thresh'"),
            std::string::npos);
}

TEST(MapIo, YamlAcceptsCommentsQuotesAndUnknownKeys) {
  RosMapMetadata meta;
  ASSERT_EQ(parse_ros_map_yaml("# map\nimage: \"my map.pgm\"  # quoted\nresolution: 0.025\n"
                               "origin: [ -1.5 , 2e1, 3.14 ]\nnegate: true\nextra:\n  nested: 1\n"
                               "occupied_thresh: 0.7\nfree_thresh: 0.2\n",
                               "m.yaml", meta),
            "");
  EXPECT_EQ(meta.image, "my map.pgm");
  EXPECT_DOUBLE_EQ(meta.resolution, 0.025);
  EXPECT_DOUBLE_EQ(meta.origin[0], -1.5);
  EXPECT_DOUBLE_EQ(meta.origin[1], 20.0);
  EXPECT_DOUBLE_EQ(meta.origin[2], 3.14);
  EXPECT_TRUE(meta.negate);
  EXPECT_DOUBLE_EQ(meta.occupied_thresh, 0.7);
  EXPECT_DOUBLE_EQ(meta.free_thresh, 0.2);
}

// A header declaring 16384 x 16384 pixels (2^28, the limit) over a file of a few bytes: refused
// from what the bytes can hold, without allocating the 256 MiB raster first.
TEST(MapIo, HugePgmHeaderOverAFewBytesAllocatesNothingLarge) {
  GrayImage img;
  for (const char* pgm : {"P2\n16384 16384\n255\n0 0 0\n", "P5\n16384 16384\n255\nxyz"}) {
    g_largest_new = 0;
    const std::string err = parse_pgm(pgm, "huge.pgm", img);
    EXPECT_LT(g_largest_new.load(), std::size_t{1} << 20) << pgm;
    EXPECT_EQ(err.rfind("huge.pgm: header says 16384x16384", 0), 0u) << err;
  }
  EXPECT_EQ(parse_pgm("P2\n16384 16384\n255\n0 0 0\n", "huge.pgm", img),
            "huge.pgm: header says 16384x16384 (268435456 values) but the 7 bytes after it hold at "
            "most 4");
  // The bound admits the densest raster: one digit and one separator per value.
  ASSERT_EQ(parse_pgm("P2 3 1 9 1 2 3", "tight.pgm", img), "");
  EXPECT_EQ(img.pixels.size(), 3u);
}

// Runs read_ros_map in a child with a deadline: a reader that blocks or reads forever fails the
// test instead of hanging it. Returns the error, or "HUNG" / "DIED".
std::string read_ros_map_within(const fs::path& yaml, double seconds) {
  int fds[2];
  if (::pipe(fds) != 0) return "pipe failed";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    GridMap m;
    const std::string err = read_ros_map(yaml, m);
    const std::string msg = err.empty() ? "OK" : err;
    (void)!::write(fds[1], msg.data(), msg.size());
    ::_exit(0);
  }
  ::close(fds[1]);
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > seconds) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      ::close(fds[0]);
      return "HUNG";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::string out;
  char buf[512];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;)
    out.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? out : "DIED";
}

// `image:` naming /dev/zero, a FIFO nobody writes or a sparse 8 GiB file: refused at once with
// the file named, never read (reading it would never end, block in open() or take 8 GiB).
TEST(MapIo, MapImageThatIsNotABoundedRegularFileIsRefused) {
  const fs::path d = out_dir("unbounded");
  write_text(d / "zero.yaml", std::string("image: /dev/zero\n") + kYamlTail);
  std::string err = read_ros_map_within(d / "zero.yaml", 20.0);
  EXPECT_EQ(err, (d / "zero.yaml").string() +
                     ": field 'image': /dev/zero: not a regular file (a character device)");
  ASSERT_EQ(::mkfifo((d / "fifo.pgm").c_str(), 0600), 0);
  write_text(d / "fifo.yaml", std::string("image: fifo.pgm\n") + kYamlTail);
  err = read_ros_map_within(d / "fifo.yaml", 20.0);
  EXPECT_EQ(err, (d / "fifo.yaml").string() + ": field 'image': " + (d / "fifo.pgm").string() +
                     ": not a regular file (a FIFO)");
  {
    const int fd = ::open((d / "sparse.pgm").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::ftruncate(fd, off_t{8} << 30), 0);
    ::close(fd);
  }
  write_text(d / "sparse.yaml", std::string("image: sparse.pgm\n") + kYamlTail);
  err = read_ros_map_within(d / "sparse.yaml", 20.0);
  EXPECT_NE(err.find((d / "sparse.pgm").string() + ": size 8589934592 bytes exceeds the limit of"),
            std::string::npos)
      << err;
  // The YAML itself: /dev/zero as the map file, and a YAML over 1 MiB.
  EXPECT_EQ(read_ros_map_within("/dev/zero", 20.0),
            "/dev/zero: not a regular file (a character device)");
  write_text(d / "big.yaml", std::string("image: m.pgm\n") + kYamlTail + std::string(2 << 20, '#'));
  EXPECT_NE(read_ros_map_within(d / "big.yaml", 20.0).find("big.yaml: size 2097"),
            std::string::npos);
  fs::remove(d / "sparse.pgm");
}

TEST(MapIo, MissingFilesAreNamed) {
  const fs::path d = out_dir("missing");
  GridMap m;
  EXPECT_EQ(read_ros_map(d / "nope.yaml", m), (d / "nope.yaml").string() + ": no such file");
  write_text(d / "a.yaml", std::string("image: gone.pgm\n") + kYamlTail);
  EXPECT_EQ(read_ros_map(d / "a.yaml", m), (d / "a.yaml").string() + ": field 'image': " +
                                               (d / "gone.pgm").string() + ": no such file");
  write_text(d / "b.pgm", "P5\n4 4\n255\nxx");
  write_text(d / "b.yaml", std::string("image: b.pgm\n") + kYamlTail);
  EXPECT_NE(
      read_ros_map(d / "b.yaml", m).find("b.pgm: header says 4x4 (16 bytes) but holds 2 bytes"),
      std::string::npos);
}

TEST(MapIo, ReadsPngImagesLikeMapServer) {
  const fs::path d = out_dir("png_in");
  cv::Mat rgb(1, 3, CV_8UC3);
  rgb.at<cv::Vec3b>(0, 0) = {0, 0, 0};
  rgb.at<cv::Vec3b>(0, 1) = {255, 255, 255};
  rgb.at<cv::Vec3b>(0, 2) = {205, 205, 205};
  ASSERT_TRUE(cv::imwrite((d / "c.png").string(), rgb));
  write_text(d / "c.yaml", std::string("image: c.png\n") + kYamlTail);
  GridMap m;
  ASSERT_EQ(read_ros_map(d / "c.yaml", m), "");
  EXPECT_EQ(m.at(0, 0), 100);
  EXPECT_EQ(m.at(1, 0), 0);
  EXPECT_EQ(m.at(2, 0), -1);
}

// Real maps from the shared data (8-bit and 16-bit RGB PNGs), checked pixel by pixel against
// the map_server rule written out in integers: mean of R, G, B (8-bit), occupied <= 89,
// free >= 206, else unknown; image row 0 is the map's top row.
TEST(MapIo, ReadsRealRadishMapPngs) {
  for (const char* name : {"intel-corrected.png", "freiburg-079-corrected.png"}) {
    const fs::path png = fs::path(SEXTANT_SHARED_DATA_DIR) / "radish" / name;
    if (!fs::exists(png)) GTEST_SKIP() << "missing " << png.string();
    const fs::path d = out_dir(std::string("radish_") + name);
    write_text(d / "m.yaml", "image: " + png.string() + "\nresolution: 0.1\norigin: [0, 0, 0]\n");
    GridMap m;
    ASSERT_EQ(read_ros_map(d / "m.yaml", m), "") << name;
    cv::Mat img = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(img.empty());
    ASSERT_EQ(m.width, img.cols);
    ASSERT_EQ(m.height, img.rows);
    const bool sixteen = img.depth() == CV_16U;
    long counts[3] = {0, 0, 0};
    for (int r = 0; r < img.rows; ++r) {
      for (int c = 0; c < img.cols; ++c) {
        int sum = 0;
        for (int k = 0; k < 3; ++k) {
          const int v = sixteen ? img.ptr<std::uint16_t>(r)[c * img.channels() + k]
                                : img.ptr<std::uint8_t>(r)[c * img.channels() + k];
          sum += sixteen ? (v * 255 + 32767) / 65535 : v;
        }
        const int avg = sum / 3;
        const int want = avg <= 89 ? 100 : (avg >= 206 ? 0 : -1);
        ASSERT_EQ(m.at(c, img.rows - 1 - r), want) << name << " pixel " << c << "," << r;
        ++counts[want == 100 ? 0 : (want == 0 ? 1 : 2)];
      }
    }
    EXPECT_GT(counts[0], 20) << name;    // walls (these renders are small: few pure-black pixels)
    EXPECT_GT(counts[1], 2000) << name;  // free space
  }
}

TEST(MapIo, PngRenderIsNorthUp) {
  const fs::path d = out_dir("render");
  GridMap m;
  m.resize(2, 2);
  m.at(0, 0) = 0;    // bottom-left free
  m.at(1, 0) = 100;  // bottom-right occupied
  m.at(0, 1) = -1;   // top-left unknown
  m.at(1, 1) = 50;   // top-right half
  ASSERT_EQ(write_map_png(d / "r.png", m), "");
  cv::Mat img = cv::imread((d / "r.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(img.type(), CV_8UC1);
  EXPECT_EQ(img.at<unsigned char>(1, 0), 255);
  EXPECT_EQ(img.at<unsigned char>(1, 1), 0);
  EXPECT_EQ(img.at<unsigned char>(0, 0), 205);
  EXPECT_NEAR(img.at<unsigned char>(0, 1), 127, 1);
}

TEST(MapIo, AtomicWriteReplacesAndLeavesNoTemporaries) {
  const fs::path d = out_dir("atomic");
  ASSERT_EQ(write_file_atomically(d / "f.txt", "first"), "");
  ASSERT_EQ(write_file_atomically(d / "f.txt", "second"), "");
  std::string s;
  ASSERT_EQ(read_whole_file(d / "f.txt", s), "");
  EXPECT_EQ(s, "second");
  int files = 0;
  for (const auto& e : fs::directory_iterator(d)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
  const std::string err = write_file_atomically(d / "no_dir" / "f.txt", "x");
  EXPECT_NE(err.find("no_dir/f.txt: cannot create temporary file"), std::string::npos) << err;
  GridMap m;
  m.resize(2, 2, 0);
  EXPECT_NE(write_ros_map(d / "no_dir" / "m.yaml", m).find("no_dir/m.pgm"), std::string::npos);
}

// A writer killed inside write_file_atomically() (here by SIGXFSZ: the child's file-size limit
// is below the payload, so the kernel ends it in the middle of write(2), as kill -9 would)
// leaves its temporary; remove_atomic_temp_files() removes exactly such files.
TEST(MapIo, TemporariesOfAKilledWriterAreRemovedAndNothingElse) {
  const fs::path d = out_dir("stale_tmp");
  ASSERT_EQ(write_file_atomically(d / "map.pgm", "old map"), "");
  const pid_t pid = fork();
  if (pid == 0) {
    const rlimit lim{4096, 4096};
    const rlimit no_core{0, 0};
    setrlimit(RLIMIT_CORE, &no_core);
    setrlimit(RLIMIT_FSIZE, &lim);
    (void)write_file_atomically(d / "map.pgm", std::string(1 << 20, 'x'));
    _exit(0);  // not reached: SIGXFSZ ends the process inside write()
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the writer was expected to be killed";
  std::vector<std::string> stale;
  for (const auto& e : fs::directory_iterator(d))
    if (e.path().filename() != "map.pgm") stale.push_back(e.path().filename().string());
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_TRUE(is_atomic_temp_name(stale[0])) << stale[0];
  // Look-alikes that are not ours stay.
  const std::vector<std::string> keep = {"map.pgm", ".map.pgm.tmp.ab",     "x.tmp.abcdef",
                                         ".hidden", ".map.pgm.tmp.abc-ef", ".tmp.abcdef"};
  for (const std::string& k : keep) {
    EXPECT_FALSE(is_atomic_temp_name(k)) << k;
    if (k != "map.pgm") std::ofstream(d / k) << "keep";
  }
  fs::create_directories(d / ".dir.tmp.abcdef");  // a folder with a temporary's name
  fs::create_symlink("map.pgm", d / ".link.tmp.abcdef");
  std::string err;
  EXPECT_EQ(remove_atomic_temp_files(d, err), 1u);
  EXPECT_EQ(err, "");
  EXPECT_FALSE(fs::exists(d / stale[0]));
  for (const std::string& k : keep) EXPECT_TRUE(fs::exists(d / k)) << k;
  EXPECT_TRUE(fs::is_directory(d / ".dir.tmp.abcdef"));
  EXPECT_TRUE(fs::is_symlink(d / ".link.tmp.abcdef"));
  std::string s;
  ASSERT_EQ(read_whole_file(d / "map.pgm", s), "");
  EXPECT_EQ(s, "old map");  // the interrupted save never replaced the file
  EXPECT_EQ(remove_atomic_temp_files(d / "missing", err), 0u);
  EXPECT_NE(err.find("missing: cannot list"), std::string::npos) << err;
}

// Seeded mutations of valid files (flipped bytes, truncation, inserted junk): the parsers either
// accept or return an error that names the file, and never crash (run under ASan/UBSan in CI).
TEST(MapIo, MutatedInputsNeverCrash) {
  std::mt19937_64 rng(77);
  const std::string yaml = std::string("image: m.pgm\nmode: trinary\n") + kYamlTail;
  GridMap m = random_map(9, 7, 4, false);
  GrayImage img;
  img.width = 9;
  img.height = 7;
  img.pixels.assign(63, 0);
  for (std::size_t i = 0; i < 63; ++i) img.pixels[i] = static_cast<std::uint8_t>(m.cells[i]);
  const std::string p5 = encode_pgm(img);
  std::string p2 = "P2\n# c\n9 7\n255\n";
  for (auto v : img.pixels) p2 += std::to_string(v) + " ";
  int accepted = 0, rejected = 0;
  for (int k = 0; k < 6000; ++k) {
    const std::string& base = k % 3 == 0 ? yaml : (k % 3 == 1 ? p5 : p2);
    std::string s = base;
    switch (rng() % 3) {
      case 0:
        for (int f = 0; f < 1 + static_cast<int>(rng() % 4); ++f)
          s[rng() % s.size()] = static_cast<char>(rng());
        break;
      case 1:
        s.resize(rng() % s.size());
        break;
      default:
        s.insert(rng() % s.size(), std::string(1 + rng() % 8, static_cast<char>(rng())));
        break;
    }
    std::string err;
    if (k % 3 == 0) {
      RosMapMetadata meta;
      err = parse_ros_map_yaml(s, "fuzz.yaml", meta);
      if (err.empty()) {
        EXPECT_GT(meta.resolution, 0.0);
        EXPECT_LE(meta.free_thresh, meta.occupied_thresh);
      }
    } else {
      GrayImage out;
      err = parse_pgm(s, "fuzz.pgm", out);
      if (err.empty()) {
        EXPECT_EQ(out.pixels.size(),
                  static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height));
      }
    }
    if (err.empty()) {
      ++accepted;
    } else {
      ++rejected;
      EXPECT_EQ(err.rfind(k % 3 == 0 ? "fuzz.yaml" : "fuzz.pgm", 0), 0u) << err;
    }
  }
  EXPECT_GT(rejected, 1000);
  EXPECT_GT(accepted, 100);  // harmless mutations (e.g. inside a pixel value) still parse
}

TEST(MapIo, ValidateNamesTheField) {
  GridMap m;
  EXPECT_NE(m.validate().find("'width'"), std::string::npos);
  m.resize(3, 2, 0);
  EXPECT_EQ(m.validate(), "");
  m.resolution = 0.0;
  EXPECT_NE(m.validate().find("'resolution'"), std::string::npos);
  m.resolution = 0.05;
  m.cells[4] = 101;
  EXPECT_NE(m.validate().find("'cells' value 101 at index 4"), std::string::npos);
  m.cells.pop_back();
  EXPECT_NE(m.validate().find("'cells' holds 5"), std::string::npos);
  EXPECT_NE(write_ros_map(fs::path(SEXTANT_TEST_OUTPUT_DIR) / "x.yaml", m).find("'cells'"),
            std::string::npos);
}

}  // namespace

// Crop box: a 100 x 60 block of known cells plus one stray return far away (dropped: fewer
// than 0.1 % of the known cells lie beyond it), grown by the margin, by points to keep, and
// clipped to the map; the crop's cells and origin against the hand-computed window.
TEST(MapCrop, BoxAroundTheKnownCellsDropsStrayReturnsAndKeepsPoints) {
  GridMap m;
  m.resolution = 0.1;
  m.origin_x = -3.0;
  m.origin_y = 2.0;
  m.resize(200, 100);
  for (int r = 20; r <= 79; ++r)
    for (int c = 50; c <= 149; ++c) m.at(c, r) = static_cast<std::int8_t>((c + r) % 101);
  m.at(195, 95) = kOccupied;
  const CellBox b = known_cells_box(m, {}, 0.5);  // 5 cells
  EXPECT_EQ(b.c0, 45);
  EXPECT_EQ(b.c1, 154);
  EXPECT_EQ(b.r0, 15);
  EXPECT_EQ(b.r1, 84);
  // A kept point in cell (100, 95): the box reaches row 95 + 5, clipped to row 99.
  const MapPoint keep[] = {{-3.0 + 10.05, 2.0 + 9.55}, {std::nan(""), 0.0}};
  const CellBox k = known_cells_box(m, keep, 0.5);
  EXPECT_EQ(k.c0, 45);
  EXPECT_EQ(k.c1, 154);
  EXPECT_EQ(k.r1, 99);
  // Nothing known: the whole map.
  GridMap empty = m;
  std::fill(empty.cells.begin(), empty.cells.end(), kUnknown);
  const CellBox all = known_cells_box(empty, {}, 0.5);
  EXPECT_EQ(all.c0, 0);
  EXPECT_EQ(all.r0, 0);
  EXPECT_EQ(all.c1, 199);
  EXPECT_EQ(all.r1, 99);

  const GridMap c = crop_map(m, b);
  ASSERT_EQ(c.width, 110);
  ASSERT_EQ(c.height, 70);
  EXPECT_EQ(c.validate(), "");
  EXPECT_NEAR(c.origin_x, -3.0 + 4.5, 1e-12);
  EXPECT_NEAR(c.origin_y, 2.0 + 1.5, 1e-12);
  for (int r = 0; r < c.height; ++r)
    for (int col = 0; col < c.width; ++col)
      ASSERT_EQ(c.at(col, r), m.at(col + 45, r + 15)) << col << "," << r;
  // With the grid turned 90 degrees the corner offset turns with it: grid +x is map +y.
  m.origin_yaw = std::acos(0.0);
  const GridMap turned = crop_map(m, b);
  EXPECT_NEAR(turned.origin_x, -3.0 - 1.5, 1e-12);
  EXPECT_NEAR(turned.origin_y, 2.0 + 4.5, 1e-12);
}
