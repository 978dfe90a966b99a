// The mapper's verified snapshot (daemons/mapper/include/sextant/mapper/verified_snapshot.hpp):
// restored whole with its resume point, or refused as a whole with a message naming the file,
// for truncated, bit-flipped and missing files of the 2D grid and of map3d.ot, a manifest that
// does not match, another grid size or octree resolution, and map files without a manifest. An
// interrupted save (restore.next/) is removed at start and the committed snapshot still loads. A
// grid.yaml naming another image than the verified grid.pgm is refused.
#include <gtest/gtest.h>
#include <lcm/eventlog.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sextant/io/ros_map.hpp>
#include <string>
#include <vector>

#include "room_log.hpp"
#include "status_log.hpp"

namespace fs = std::filesystem;
using mapper_test::detail_value;
using mapper_test::last_status;

namespace {
const std::string kOut = SEXTANT_TEST_OUTPUT_DIR;
const std::string kExe = std::string(SEXTANT_BINARY_DIR) + "/daemons/mapper/sextant-mapper";
const std::string kGeometry =
    " --origin_x -2 --origin_y -2 --width 200 --height 160 --octree_resolution 0.1";
constexpr int kScans = 60;  // room scans at 1.0 s + 0.2 s k; clouds after them

std::string read_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void write_all(const std::string& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << bytes;
}

// Room scans [k0, k1) followed by `clouds` small clouds stamped after every scan.
void make_mixed_log(const std::string& path, int k0, int k1, int clouds, std::int64_t cloud_t0) {
  mapper_test::make_log(path, k0, k1);
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "a");
  ASSERT_NE(log, nullptr);
  mapper_test::write_clouds(log, clouds, 0, cloud_t0);
  lcm_eventlog_destroy(log);
}

struct MapperRun {
  int code = -1;
  std::string err;
  std::string detail;
  std::string last_error;
};

MapperRun run_mapper(const std::string& dir, const std::string& log, const std::string& snap,
                     const std::string& extra = kGeometry) {
  const std::string out = dir + "/out.lcm", err = dir + "/err.txt";
  const std::string cmd =
      kExe + " --replay_in " + log + " --replay_out " + out + " --snapshot_dir " + snap + extra +
      " --publish_period 3600 --octomap_period 3600 --snapshot_period 1000 > " + err + " 2>&1";
  MapperRun r;
  const int st = std::system(cmd.c_str());
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.err = read_all(err);
  if (const auto s = last_status(out)) {
    r.detail = s->detail;
    r.last_error = s->last_error;
  }
  return r;
}

// The committed snapshot of the first part of the drive, made once per test case.
std::string make_snapshot(const std::string& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  make_mixed_log(dir + "/first.lcm", 0, 30, 6, 40'000'000);
  const MapperRun r = run_mapper(dir, dir + "/first.lcm", dir + "/snap");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.detail.find("restore=absent"), std::string::npos) << r.detail;
  EXPECT_TRUE(fs::exists(dir + "/snap/restore/manifest"));
  EXPECT_FALSE(fs::exists(dir + "/snap/restore.next"));
  return dir + "/snap";
}

// The second run over the whole drive: scans and clouds of the first part are skipped only when
// the snapshot was restored.
void expect_refused(const MapperRun& r, const std::string& file, const std::string& what) {
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.detail.find("restore=refused"), std::string::npos) << what << ": " << r.detail;
  EXPECT_NE(r.err.find("refused, nothing restored"), std::string::npos) << what << ": " << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos)
      << what << ": the message names " << file << ": " << r.err;
  EXPECT_NE(r.last_error.find(file), std::string::npos) << what << ": " << r.last_error;
  // Nothing of it applied: no resume point either, every scan and cloud is inserted.
  EXPECT_EQ(detail_value(r.detail, "skipped_resumed"), 0) << what << ": " << r.detail;
  EXPECT_EQ(detail_value(r.detail, "inserted"), kScans) << what << ": " << r.detail;
  EXPECT_EQ(detail_value(r.detail, "clouds_inserted"), 10) << what << ": " << r.detail;
}

}  // namespace

TEST(MapperSnapshot, CleanSnapshotIsRestoredWithItsResumePoint) {
  const std::string d = kOut + "/snapshot_clean";
  const std::string snap = make_snapshot(d);
  make_mixed_log(d + "/full.lcm", 0, kScans, 10, 40'000'000);
  const MapperRun r = run_mapper(d, d + "/full.lcm", snap);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.detail.find("restore=restored"), std::string::npos) << r.detail;
  EXPECT_NE(r.err.find("verified and restored: grid"), std::string::npos) << r.err;
  EXPECT_EQ(detail_value(r.detail, "skipped_resumed"), 30 + 6) << r.detail;
  EXPECT_EQ(detail_value(r.detail, "inserted"), kScans - 30) << r.detail;
  EXPECT_EQ(detail_value(r.detail, "clouds_inserted"), 4) << r.detail;
  EXPECT_EQ(r.last_error, "");
}

TEST(MapperSnapshot, DamagedFilesAreRefusedAsAWhole) {
  const std::string d = kOut + "/snapshot_damaged";
  const std::string clean = make_snapshot(d);
  make_mixed_log(d + "/full.lcm", 0, kScans, 10, 40'000'000);
  std::mt19937_64 rng(20240617);
  int trials = 0;
  for (const std::string file : {"grid.pgm", "grid.yaml", "map3d.ot", "manifest"}) {
    for (const std::string fault :
         {"truncate", "bitflip", "bitflip", "bitflip", "delete", "empty"}) {
      const std::string snap = d + "/case";
      fs::remove_all(snap);
      fs::copy(clean, snap, fs::copy_options::recursive);
      const std::string path = snap + "/restore/" + file;
      std::string bytes = read_all(path);
      ASSERT_GT(bytes.size(), 8u) << path;
      if (fault == "truncate") {
        bytes.resize(std::uniform_int_distribution<std::size_t>(1, bytes.size() - 1)(rng));
        write_all(path, bytes);
      } else if (fault == "bitflip") {
        const std::size_t at = std::uniform_int_distribution<std::size_t>(0, bytes.size() - 1)(rng);
        bytes[at] =
            static_cast<char>(bytes[at] ^ (1 << std::uniform_int_distribution<int>(0, 7)(rng)));
        write_all(path, bytes);
      } else if (fault == "delete") {
        fs::remove(path);
      } else {
        write_all(path, "");
      }
      ++trials;
      expect_refused(run_mapper(d, d + "/full.lcm", snap), file == "manifest" ? "manifest" : file,
                     file + " " + fault);
    }
  }
  EXPECT_EQ(trials, 24);
}

TEST(MapperSnapshot, AnotherGridSizeOrOctreeResolutionIsRefusedWithoutItsResumePoint) {
  const std::string d = kOut + "/snapshot_geometry";
  const std::string clean = make_snapshot(d);
  make_mixed_log(d + "/full.lcm", 0, kScans, 10, 40'000'000);
  for (const std::string& change : {std::string(" --width 220"), std::string(" --resolution 0.1"),
                                    std::string(" --octree_resolution 0.2")}) {
    const std::string snap = d + "/case";
    fs::remove_all(snap);
    fs::copy(clean, snap, fs::copy_options::recursive);
    // The later option wins: the same geometry but for `change`.
    const MapperRun r = run_mapper(d, d + "/full.lcm", snap, kGeometry + change);
    expect_refused(r, change.find("octree") != std::string::npos ? "map3d.ot" : "grid.yaml",
                   change);
  }
}

TEST(MapperSnapshot, MapFilesWithoutAManifestAreNotRestored) {
  const std::string d = kOut + "/snapshot_legacy";
  const std::string clean = make_snapshot(d);
  make_mixed_log(d + "/full.lcm", 0, kScans, 10, 40'000'000);
  // The files for people are all there and readable; only the verified snapshot is gone.
  fs::remove_all(clean + "/restore");
  sextant::map_io::GridMap m;
  ASSERT_EQ(sextant::map_io::read_ros_map(clean + "/map.yaml", m), "");
  const MapperRun r = run_mapper(d, d + "/full.lcm", clean);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.detail.find("restore=refused"), std::string::npos) << r.detail;
  EXPECT_NE(r.err.find("has no verified snapshot"), std::string::npos) << r.err;
  EXPECT_EQ(detail_value(r.detail, "skipped_resumed"), 0) << r.detail;
  EXPECT_EQ(detail_value(r.detail, "inserted"), kScans) << r.detail;
}

TEST(MapperSnapshot, InterruptedSaveIsRemovedAndTheCommittedSnapshotLoads) {
  const std::string d = kOut + "/snapshot_interrupted";
  const std::string snap = make_snapshot(d);
  make_mixed_log(d + "/full.lcm", 0, kScans, 10, 40'000'000);
  // What a save killed before its commit leaves: a partial next snapshot.
  fs::create_directories(snap + "/restore.next");
  write_all(snap + "/restore.next/grid.pgm", "P5\n200 160\n255\n");
  write_all(snap + "/restore.next/.manifest.tmp.Ab12Cd", "partial");
  const MapperRun r = run_mapper(d, d + "/full.lcm", snap);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("cleaned up an interrupted save"), std::string::npos) << r.err;
  EXPECT_NE(r.detail.find("restore=restored"), std::string::npos) << r.detail;
  EXPECT_EQ(detail_value(r.detail, "skipped_resumed"), 30 + 6) << r.detail;
  EXPECT_FALSE(fs::exists(snap + "/restore.next"));
  // The final save committed a new snapshot: it restores too, and holds every scan.
  const MapperRun again = run_mapper(d, d + "/full.lcm", snap);
  EXPECT_NE(again.detail.find("restore=restored"), std::string::npos) << again.detail;
  EXPECT_EQ(detail_value(again.detail, "skipped_resumed"), kScans + 10) << again.detail;
}

TEST(MapperSnapshot, CommitStoppedBetweenItsTwoRenamesIsFinishedAtStart) {
  const std::string d = kOut + "/snapshot_two_renames";
  const std::string snap = make_snapshot(d);
  make_mixed_log(d + "/full.lcm", 0, kScans, 10, 40'000'000);
  // Where the filesystem has no RENAME_EXCHANGE the commit renames restore/ to restore.prev/,
  // then restore.next/ to restore/: killed in between, only restore.prev/ is there.
  fs::rename(snap + "/restore", snap + "/restore.prev");
  const MapperRun r = run_mapper(d, d + "/full.lcm", snap);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("cleaned up an interrupted save"), std::string::npos) << r.err;
  EXPECT_NE(r.detail.find("restore=restored"), std::string::npos) << r.detail;
  EXPECT_EQ(detail_value(r.detail, "skipped_resumed"), 30 + 6) << r.detail;
  EXPECT_FALSE(fs::exists(snap + "/restore.prev"));
}

namespace {
// CRC-32 (IEEE 802.3, reflected 0xEDB88320: zlib's crc32), for manifests the test rewrites.
std::uint32_t crc32_ieee(const std::string& bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const char ch : bytes) {
    c ^= static_cast<unsigned char>(ch);
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}
std::string hex8(std::uint32_t v) {
  char b[9];
  std::snprintf(b, sizeof b, "%08x", v);
  return b;
}
}  // namespace

// A snapshot whose grid.yaml names another image than the verified grid.pgm, with a manifest
// that matches the edited grid.yaml (size, CRC, manifest CRC): the image it names was never
// checked, so the snapshot is refused naming grid.yaml's 'image' (the restore parses the
// verified bytes; it never opens a file the YAML names).
TEST(MapperSnapshot, GridYamlNamingAnotherImageIsRefused) {
  const std::string d = kOut + "/snapshot_other_image";
  const std::string snap = make_snapshot(d);
  make_mixed_log(d + "/full.lcm", 0, kScans, 10, 40'000'000);
  const std::string dir = snap + "/restore/";
  // A readable image of the right size that is not the verified one: every cell unknown.
  std::string pgm = read_all(dir + "grid.pgm");
  const std::string header = "P5\n200 160\n255\n";
  ASSERT_EQ(pgm.compare(0, header.size(), header), 0) << pgm.substr(0, 20);
  std::fill(pgm.begin() + static_cast<std::ptrdiff_t>(header.size()), pgm.end(), '\xff');
  write_all(dir + "other.pgm", pgm);
  std::string yaml = read_all(dir + "grid.yaml");
  ASSERT_EQ(yaml.rfind("image: grid.pgm\n", 0), 0u) << yaml;
  yaml.replace(0, 15, "image: other.pgm");
  write_all(dir + "grid.yaml", yaml);
  // The manifest, rewritten to match: the grid.yaml line, then the manifest's own CRC.
  std::string manifest = read_all(dir + "manifest");
  const std::size_t line = manifest.find("file grid.yaml ");
  ASSERT_NE(line, std::string::npos) << manifest;
  manifest.replace(line, manifest.find('\n', line) - line,
                   "file grid.yaml " + std::to_string(yaml.size()) + " " + hex8(crc32_ieee(yaml)));
  const std::size_t tail = manifest.find("manifest_crc32 ");
  ASSERT_NE(tail, std::string::npos) << manifest;
  manifest.resize(tail);
  manifest += "manifest_crc32 " + hex8(crc32_ieee(manifest)) + "\n";
  write_all(dir + "manifest", manifest);
  const MapperRun r = run_mapper(d, d + "/full.lcm", snap);
  expect_refused(r, "grid.yaml", "image: other.pgm");
  EXPECT_NE(r.err.find("field 'image': 'other.pgm'"), std::string::npos) << r.err;
}
